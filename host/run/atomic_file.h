#pragma once
// Outputs are written to a temporary file beside the target and renamed over it, so a reader
// never sees half a file and a failed write leaves the old file (or none) in place.
#include <filesystem>
#include <string_view>

namespace emovae::run {

void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace emovae::run
