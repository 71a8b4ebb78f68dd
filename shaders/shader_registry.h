#pragma once
// The SPIR-V of every kernel in shaders/, compiled at build time and linked into the binary.
// The program never reads shader files at run time.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace emovae::shaders {

struct KernelEntry {
  std::string_view name;
  const std::span<const uint32_t>* words;
};

// Generated at configure time from the list of shaders/*.comp.
const std::span<const KernelEntry> kernel_table();

// Throws std::runtime_error naming the kernel when no kernel of that name was built in.
std::span<const uint32_t> spirv(std::string_view name);

}  // namespace emovae::shaders
