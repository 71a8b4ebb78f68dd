#pragma once
// The safetensors format: an 8-byte little-endian header length, a JSON header naming each
// tensor's dtype, shape and byte range, then the raw little-endian data. Only F32 tensors.
// Python's `safetensors` and numpy read these files.
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace emovae::run {

struct NamedTensor {
  std::vector<int64_t> shape;
  std::vector<float> values;
};

struct SafetensorsFile {
  std::map<std::string, std::string> metadata;
  std::map<std::string, NamedTensor> tensors;
};

class SafetensorsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Written to a temporary file and renamed: a failure leaves the previous file untouched.
void write_safetensors(const std::filesystem::path& path, const SafetensorsFile& file);
// Checks the header and every tensor's byte range against the file; errors name the file and
// the tensor or byte offset.
SafetensorsFile read_safetensors(const std::filesystem::path& path);

}  // namespace emovae::run
