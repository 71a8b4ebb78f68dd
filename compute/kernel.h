#pragma once
// A compute pipeline built from embedded SPIR-V: its descriptor layout, push constants and
// specialization constants. Created once at start-up (each creation is a JIT compile).
#include <cstdint>
#include <string>
#include <vector>

#include "compute/context.h"

namespace emovae::compute {

enum class Binding {
  Storage,  // layout(std430) buffer
  Texel,    // uniform samplerBuffer (vec4 texels over the same VkBuffer)
  Image,    // rgba32f imageBuffer: vec4 stores (storage texel buffer)
};

VkDescriptorType descriptor_type(Binding binding);

struct KernelSpec {
  std::string name;                 // a shaders/*.comp file name without extension
  std::vector<Binding> bindings;    // binding i of set 0
  uint32_t push_constant_bytes = 0;
  std::vector<uint32_t> specialization;  // constant_id i gets specialization[i]
  uint32_t invocations = 1;              // per workgroup, as the shader's local size makes it
};

class Kernel {
 public:
  Kernel(const Context& context, KernelSpec spec);
  ~Kernel();
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  const KernelSpec& spec() const { return spec_; }
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }

 private:
  void release();
  const Context& context_;
  KernelSpec spec_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace emovae::compute
