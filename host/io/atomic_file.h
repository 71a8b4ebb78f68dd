#pragma once
// Outputs are written to a temporary file beside the target and renamed over it, so a reader
// never sees half a file and a failed write leaves the old file (or none) in place. The bottom
// layer: motion files, checkpoints, tables and pictures all go through here.
#include <filesystem>
#include <functional>
#include <string_view>

namespace emovae::io {

void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

// A table (CSV, Markdown, the loss log): refused, naming the file and its line, if any field is
// a non-finite number ("nan", "inf"), so that no table a command writes ever holds one.
void write_table_atomically(const std::filesystem::path& path, std::string_view contents);

// For files that a library writes itself (cairo's PNG and SVG): `write` fills the temporary
// path it is given and returns whether it succeeded; the file is then renamed into place.
void write_atomically_with(const std::filesystem::path& path,
                           const std::function<bool(const std::filesystem::path& temporary)>& write);

}  // namespace emovae::io
