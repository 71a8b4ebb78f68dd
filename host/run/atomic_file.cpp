#include "host/run/atomic_file.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace emovae::run {

void write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  std::filesystem::path temporary = path;
  temporary += ".tmp." + std::to_string(::getpid());
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (!file) throw std::runtime_error(path.string() + ": cannot create " + temporary.string());
  bool ok = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  ok = (std::fflush(file) == 0) && ok;
  ok = (::fsync(::fileno(file)) == 0) && ok;
  ok = (std::fclose(file) == 0) && ok;
  if (!ok) {
    std::filesystem::remove(temporary);
    throw std::runtime_error(path.string() + ": writing failed (disk full?); the previous file is untouched");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary);
    throw std::runtime_error(path.string() + ": cannot rename the written file into place: " + error.message());
  }
}

}  // namespace emovae::run
