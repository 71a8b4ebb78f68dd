#pragma once
// One Vulkan instance, one chosen physical device, its compute queue and command pool.
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "compute/error.h"
#include "compute/vk_loader.h"

namespace emovae::compute {

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;    // "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other"
  std::string driver;  // driver name and version string
  bool is_cpu = false;
};

struct ContextOptions {
  // Index ("1") or case-insensitive name substring ("llvmpipe"). Empty: EMOVAE_DEVICE, else the
  // first discrete GPU, else an integrated or virtual GPU, else a CPU device.
  std::string device;
  // Validation layers: on when asked, by EMOVAE_VALIDATION=1, or in debug builds (unless
  // EMOVAE_VALIDATION=0); off when the layer is absent.
  bool validation = false;
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Every device the loader sees, in its order (the indices --device takes).
  static std::vector<DeviceInfo> list_devices();
  // Whether the Khronos validation layer is installed.
  static bool validation_available();

  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  VkCommandPool command_pool() const { return pool_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }
  bool validation_enabled() const { return validation_; }

  // A memory type allowed by `type_bits` with all of `required`; prefers types that also have
  // `preferred`. Throws when none has `required`.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                       VkMemoryPropertyFlags preferred = 0) const;

  // Validation-layer errors and warnings seen so far (tests fail on any).
  std::vector<std::string> validation_messages() const;
  void clear_validation_messages();

  // Submits and blocks until the queue has finished it.
  void submit_and_wait(VkCommandBuffer commands) const;

 private:
  void release();
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self);
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  bool validation_ = false;
  DeviceInfo info_;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  mutable std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

}  // namespace emovae::compute
