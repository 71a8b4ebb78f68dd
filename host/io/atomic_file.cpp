#include "host/io/atomic_file.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace emovae::io {
namespace {

std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  std::filesystem::path temporary = path;
  temporary += ".tmp." + std::to_string(::getpid());
  return temporary;
}

void rename_into_place(const std::filesystem::path& temporary, const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary);
    throw std::runtime_error(path.string() + ": cannot rename the written file into place: " + error.message());
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path temporary = temporary_beside(path);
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
  rename_into_place(temporary, path);
}

void write_atomically_with(const std::filesystem::path& path,
                           const std::function<bool(const std::filesystem::path& temporary)>& write) {
  const std::filesystem::path temporary = temporary_beside(path);
  bool ok = false;
  try {
    ok = write(temporary);
  } catch (...) {
    std::filesystem::remove(temporary);
    throw;
  }
  if (!ok) {
    std::filesystem::remove(temporary);
    throw std::runtime_error(path.string() + ": writing failed; the previous file is untouched");
  }
  rename_into_place(temporary, path);
}

}  // namespace emovae::io
