#pragma once
// Inputs named on a command line or in Python: a missing file and something that is not a file
// (a folder, /dev/null) are told apart, before anything tries to read them.
#include <filesystem>
#include <string>

namespace emovae::io {

// Throws std::runtime_error "PATH (WHAT): no such file", or "PATH (WHAT): is a folder|a device
// ..., not a file: EXPECTED is expected", unless `path` is a regular file. An empty `what` leaves
// the parenthesis out.
void require_file(const std::filesystem::path& path, const std::string& what, const std::string& expected);

}  // namespace emovae::io
