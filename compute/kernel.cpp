#include "compute/kernel.h"

#include "shader_registry.h"

namespace emovae::compute {

VkDescriptorType descriptor_type(Binding binding) {
  switch (binding) {
    case Binding::Storage: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case Binding::Texel: return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    case Binding::Image: return VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
  }
  return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

Kernel::Kernel(const Context& context, KernelSpec spec) : context_(context), spec_(std::move(spec)) {
  std::span<const uint32_t> code;
  try {
    code = shaders::spirv(spec_.name);
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  if (spec_.push_constant_bytes > context.properties().limits.maxPushConstantsSize)
    throw Error("kernel " + spec_.name + " needs " + std::to_string(spec_.push_constant_bytes) +
                " bytes of push constants; the device allows " +
                std::to_string(context.properties().limits.maxPushConstantsSize));
  if (spec_.invocations > context.properties().limits.maxComputeWorkGroupInvocations)
    throw Error("kernel " + spec_.name + " runs " + std::to_string(spec_.invocations) +
                " invocations per workgroup; the device allows " +
                std::to_string(context.properties().limits.maxComputeWorkGroupInvocations) +
                " (maxComputeWorkGroupInvocations)");
  VkDevice device = context.device();
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (uint32_t i = 0; i < spec_.bindings.size(); ++i) {
    VkDescriptorSetLayoutBinding b{};
    b.binding = i;
    b.descriptorType = descriptor_type(spec_.bindings[i]);
    b.descriptorCount = 1;
    b.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    bindings.push_back(b);
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = static_cast<uint32_t>(bindings.size());
  set_info.pBindings = bindings.data();

  VkShaderModule module = VK_NULL_HANDLE;
  try {
    check(vk::vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, spec_.push_constant_bytes};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout_;
    layout_info.pushConstantRangeCount = spec_.push_constant_bytes ? 1 : 0;
    layout_info.pPushConstantRanges = &range;
    check(vk::vkCreatePipelineLayout(device, &layout_info, nullptr, &layout_), "vkCreatePipelineLayout");

    VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    module_info.codeSize = code.size_bytes();
    module_info.pCode = code.data();
    check(vk::vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule");

    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t i = 0; i < spec_.specialization.size(); ++i)
      entries.push_back({i, static_cast<uint32_t>(i * sizeof(uint32_t)), sizeof(uint32_t)});
    VkSpecializationInfo spec_info{static_cast<uint32_t>(entries.size()), entries.data(),
                                   spec_.specialization.size() * sizeof(uint32_t), spec_.specialization.data()};
    VkComputePipelineCreateInfo pipeline_info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeline_info.stage.module = module;
    pipeline_info.stage.pName = "main";
    pipeline_info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec_info;
    pipeline_info.layout = layout_;
    check(vk::vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &pipeline_),
          ("creating the pipeline of kernel " + spec_.name).c_str());
  } catch (...) {
    if (module) vk::vkDestroyShaderModule(device, module, nullptr);
    release();
    throw;
  }
  vk::vkDestroyShaderModule(device, module, nullptr);
}

Kernel::~Kernel() { release(); }

void Kernel::release() {
  VkDevice device = context_.device();
  if (pipeline_) vk::vkDestroyPipeline(device, pipeline_, nullptr);
  if (layout_) vk::vkDestroyPipelineLayout(device, layout_, nullptr);
  if (set_layout_) vk::vkDestroyDescriptorSetLayout(device, set_layout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

}  // namespace emovae::compute
