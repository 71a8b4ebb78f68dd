#pragma once
// The Vulkan entry points this project uses, loaded from libvulkan.so.1 at run time, so that a
// machine without the loader gets a clear message instead of a program that cannot start.
#include <vulkan/vulkan.h>

#define EMOVAE_VK_INSTANCE_FUNCTIONS(X)                                                        \
  X(vkDestroyInstance) X(vkEnumeratePhysicalDevices) X(vkGetPhysicalDeviceProperties)          \
  X(vkGetPhysicalDeviceFeatures) X(vkGetPhysicalDeviceQueueFamilyProperties)                   \
  X(vkGetPhysicalDeviceMemoryProperties) X(vkGetPhysicalDeviceProperties2)                     \
  X(vkCreateDevice) X(vkGetDeviceProcAddr) X(vkCreateDebugUtilsMessengerEXT)                   \
  X(vkDestroyDebugUtilsMessengerEXT)

#define EMOVAE_VK_DEVICE_FUNCTIONS(X)                                                          \
  X(vkDestroyDevice) X(vkGetDeviceQueue) X(vkDeviceWaitIdle) X(vkQueueSubmit) X(vkQueueWaitIdle) \
  X(vkCreateBuffer) X(vkDestroyBuffer) X(vkGetBufferMemoryRequirements) X(vkAllocateMemory)     \
  X(vkFreeMemory) X(vkBindBufferMemory) X(vkMapMemory) X(vkUnmapMemory)                         \
  X(vkCreateBufferView) X(vkDestroyBufferView) X(vkCreateShaderModule) X(vkDestroyShaderModule) \
  X(vkCreateDescriptorSetLayout) X(vkDestroyDescriptorSetLayout) X(vkCreatePipelineLayout)      \
  X(vkDestroyPipelineLayout) X(vkCreateComputePipelines) X(vkDestroyPipeline)                   \
  X(vkCreateDescriptorPool) X(vkDestroyDescriptorPool) X(vkAllocateDescriptorSets)              \
  X(vkUpdateDescriptorSets) X(vkCreateCommandPool) X(vkDestroyCommandPool)                      \
  X(vkAllocateCommandBuffers) X(vkFreeCommandBuffers) X(vkBeginCommandBuffer)                   \
  X(vkEndCommandBuffer) X(vkCmdBindPipeline) X(vkCmdBindDescriptorSets) X(vkCmdPushConstants)   \
  X(vkCmdDispatch) X(vkCmdPipelineBarrier) X(vkCmdCopyBuffer) X(vkCmdFillBuffer)                \
  X(vkCmdWriteTimestamp) X(vkCmdResetQueryPool) X(vkCreateQueryPool) X(vkDestroyQueryPool)      \
  X(vkGetQueryPoolResults) X(vkCreateFence) X(vkDestroyFence) X(vkWaitForFences)                \
  X(vkResetFences) X(vkFlushMappedMemoryRanges) X(vkInvalidateMappedMemoryRanges)

namespace emovae::vk {
#define EMOVAE_DECLARE(name) extern PFN_##name name;
EMOVAE_DECLARE(vkGetInstanceProcAddr)
EMOVAE_DECLARE(vkCreateInstance)
EMOVAE_DECLARE(vkEnumerateInstanceLayerProperties)
EMOVAE_DECLARE(vkEnumerateInstanceExtensionProperties)
EMOVAE_VK_INSTANCE_FUNCTIONS(EMOVAE_DECLARE)
EMOVAE_VK_DEVICE_FUNCTIONS(EMOVAE_DECLARE)
#undef EMOVAE_DECLARE

// Opens the loader; throws compute::Error with installation advice when it is absent.
void load_global();
void load_instance(VkInstance instance);
void load_device(VkDevice device);
}  // namespace emovae::vk
