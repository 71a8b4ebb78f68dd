#include "host/io/atomic_file.h"

#include <cctype>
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

void write_table_atomically(const std::filesystem::path& path, std::string_view contents) {
  // Fields are separated by commas, bars, spaces or brackets; "nan", "-nan", "inf", "-inf" (any
  // case, as printf writes them, a trailing % allowed) are the non-finite numbers.
  auto non_finite = [](std::string_view field) {
    if (!field.empty() && (field.front() == '-' || field.front() == '+')) field.remove_prefix(1);
    if (!field.empty() && field.back() == '%') field.remove_suffix(1);
    std::string lower;
    for (char c : field) lower += char(std::tolower(static_cast<unsigned char>(c)));
    return lower == "nan" || lower == "inf" || lower == "infinity";
  };
  size_t line = 1, start = 0;
  for (size_t i = 0; i <= contents.size(); ++i) {
    const char c = i < contents.size() ? contents[i] : '\n';
    if (c == ',' || c == '|' || c == ' ' || c == '\t' || c == '(' || c == ')' || c == '[' || c == ']' || c == '\n') {
      if (non_finite(contents.substr(start, i - start)))
        throw std::runtime_error(path.string() + ":" + std::to_string(line) + ": a non-finite value ('" +
                                 std::string(contents.substr(start, i - start)) +
                                 "') would be written into this table; nothing was written");
      start = i + 1;
      line += c == '\n';
    }
  }
  write_file_atomically(path, contents);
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
