#pragma once
// One Vulkan instance, one chosen physical device, its compute queue and command pool.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "compute/error.h"
#include "compute/vk_loader.h"

namespace emovae::compute {

class MemoryPool;
class Transfers;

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
  // Validation layers, with synchronization validation: on when asked, by EMOVAE_VALIDATION=1,
  // or in debug builds (unless EMOVAE_VALIDATION=0); off when the layer is absent.
  bool validation = false;
  // Treat device memory as a discrete GPU's: never map it, reach it through staging copies
  // only, even where the host could map it (lavapipe). Also set by EMOVAE_VK_MEMORY=discrete.
  // This is how a machine without a GPU tests the paths a GPU takes.
  bool imitate_discrete_gpu = false;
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
  VkQueue queue() const { return queue_; }
  VkCommandPool command_pool() const { return pool_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }
  bool validation_enabled() const { return validation_; }
  bool imitates_discrete_gpu() const { return imitate_discrete_; }
  // Timestamps on the compute queue: bits that are valid in each (0: the queue has none).
  uint32_t timestamp_valid_bits() const { return timestamp_bits_; }
  // Memory types and heaps, one line each, for `emovae devices`.
  std::string describe_memory() const;

  MemoryPool& memory() const { return *memory_pool_; }
  Transfers& transfers() const { return *transfers_; }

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
  uint32_t timestamp_bits_ = 0;
  bool validation_ = false;
  bool imitate_discrete_ = false;
  std::unique_ptr<MemoryPool> memory_pool_;
  std::unique_ptr<Transfers> transfers_;
  DeviceInfo info_;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  mutable std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

}  // namespace emovae::compute
