#include "backends.h"

namespace emovae::testing {

nn::CpuBackend& cpu() {
  static nn::CpuBackend backend(2);
  return backend;
}

nn::CpuBackend& cpu_eigen() {
  static nn::CpuBackend backend(2, false);
  return backend;
}

nn::VulkanBackend& vulkan() {
  static nn::VulkanBackend backend(nn::VulkanOptions{"", true});
  return backend;
}

namespace {
nn::VulkanBackend* shared_tiles_backend = nullptr;  // created on first use
}  // namespace

nn::VulkanBackend& vulkan_shared_tiles() {
  static nn::VulkanBackend backend(nn::VulkanOptions{"", true, false, nn::GemmKernel::SharedTiles});
  shared_tiles_backend = &backend;
  return backend;
}

void expect_no_validation_messages() {
  for (nn::VulkanBackend* backend : {&vulkan(), shared_tiles_backend}) {
    if (!backend) continue;
    auto& context = backend->context();
    for (const auto& message : context.validation_messages()) ADD_FAILURE() << "validation layer: " << message;
    context.clear_validation_messages();
  }
}

std::vector<float> uniform_values(size_t count, float low, float high, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(low, high);
  std::vector<float> v(count);
  for (auto& x : v) x = dist(rng);
  return v;
}

nn::Tensor tensor_with(nn::Backend& backend, uint32_t groups, uint32_t rows, uint32_t cols,
                       const std::vector<float>& values) {
  nn::Tensor t = backend.alloc(groups, rows, cols);
  backend.write(t, values);
  return t;
}

}  // namespace emovae::testing
