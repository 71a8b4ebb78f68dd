#include "host/run/safetensors.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian");

namespace emovae::run {

void write_safetensors(const std::filesystem::path& path, const SafetensorsFile& file) {
  nlohmann::json header;
  header["__metadata__"] = file.metadata;
  uint64_t offset = 0;
  for (const auto& [name, t] : file.tensors) {
    int64_t count = 1;
    for (int64_t d : t.shape) count *= d;
    if (count != int64_t(t.values.size()))
      throw SafetensorsError(path.string() + ": tensor '" + name + "' has " + std::to_string(t.values.size()) +
                             " values for its shape");
    uint64_t bytes = t.values.size() * sizeof(float);
    header[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string json = header.dump();
  json.append((8 - json.size() % 8) % 8, ' ');  // data starts 8-byte aligned
  std::string out(8, '\0');
  uint64_t length = json.size();
  std::memcpy(out.data(), &length, 8);
  out += json;
  out.reserve(out.size() + offset);
  for (const auto& [name, t] : file.tensors)
    out.append(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float));
  io::write_file_atomically(path, out);
}

SafetensorsFile read_safetensors(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SafetensorsError(path.string() + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  auto fail = [&](const std::string& what) -> SafetensorsError { return SafetensorsError(path.string() + ": " + what); };
  if (size < 8) throw fail("file of " + std::to_string(size) + " bytes is too short for a safetensors header");
  uint64_t length = 0;
  in.read(reinterpret_cast<char*>(&length), 8);
  if (length > size - 8)
    throw fail("the header length at byte 0 says " + std::to_string(length) + " bytes, but only " +
               std::to_string(size - 8) + " follow (truncated or not a safetensors file)");
  std::string json(length, '\0');
  in.read(json.data(), std::streamsize(length));
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(json);
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("the JSON header (bytes 8..") + std::to_string(8 + length) + ") is corrupt: " + e.what());
  }
  if (!header.is_object()) throw fail("the JSON header is not an object");
  SafetensorsFile file;
  const uint64_t data_start = 8 + length, data_size = size - data_start;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      for (const auto& [k, v] : entry.items())
        if (v.is_string()) file.metadata[k] = v.get<std::string>();
      continue;
    }
    try {
      if (entry.at("dtype").get<std::string>() != "F32")
        throw fail("tensor '" + name + "' has dtype " + entry.at("dtype").get<std::string>() + ", expected F32");
      NamedTensor t;
      t.shape = entry.at("shape").get<std::vector<int64_t>>();
      auto offsets = entry.at("data_offsets").get<std::vector<uint64_t>>();
      int64_t count = 1;
      for (int64_t d : t.shape) {
        if (d < 0) throw fail("tensor '" + name + "' has a negative dimension");
        count *= d;
      }
      if (offsets.size() != 2 || offsets[1] < offsets[0] || offsets[1] - offsets[0] != uint64_t(count) * 4)
        throw fail("tensor '" + name + "': data_offsets do not match its shape");
      if (offsets[1] > data_size)
        throw fail("tensor '" + name + "' needs bytes " + std::to_string(data_start + offsets[0]) + ".." +
                   std::to_string(data_start + offsets[1]) + ", but the file ends at byte " + std::to_string(size) +
                   " (truncated)");
      t.values.resize(size_t(count));
      in.seekg(std::streamoff(data_start + offsets[0]));
      in.read(reinterpret_cast<char*>(t.values.data()), std::streamsize(count * 4));
      if (!in) throw fail("reading tensor '" + name + "' failed");
      file.tensors[name] = std::move(t);
    } catch (const nlohmann::json::exception& e) {
      throw fail("tensor '" + name + "': malformed header entry: " + e.what());
    }
  }
  return file;
}

}  // namespace emovae::run
