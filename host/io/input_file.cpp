#include "host/io/input_file.h"

#include <stdexcept>

namespace emovae::io {

void require_file(const std::filesystem::path& path, const std::string& what, const std::string& expected) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_regular_file(status)) return;
  const std::string name = path.string() + (what.empty() ? "" : " (" + what + ")");
  if (!fs::exists(status)) throw std::runtime_error(name + ": no such file");
  const char* kind = fs::is_directory(status)                                         ? "a folder"
                     : fs::is_character_file(status) || fs::is_block_file(status) ? "a device"
                     : fs::is_fifo(status)                                            ? "a pipe"
                     : fs::is_socket(status)                                          ? "a socket"
                                                                                      : "not a regular file";
  throw std::runtime_error(name + ": is " + std::string(kind) + ", not a file: " + expected + " is expected");
}

}  // namespace emovae::io
