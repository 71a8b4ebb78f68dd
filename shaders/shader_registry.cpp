#include "shader_registry.h"

#include <stdexcept>
#include <string>

namespace emovae::shaders {

std::span<const uint32_t> spirv(std::string_view name) {
  std::string known;
  for (const KernelEntry& entry : kernel_table()) {
    if (entry.name == name) return *entry.words;
    known += (known.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw std::runtime_error("no kernel named '" + std::string(name) + "' is built in (built in: " + known + ")");
}

}  // namespace emovae::shaders
