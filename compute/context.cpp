#include "compute/context.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "compute/memory.h"
#include "compute/transfers.h"

namespace emovae::compute {

const char* result_name(VkResult result) {
  switch (result) {
#define EMOVAE_CASE(r) case r: return #r;
    EMOVAE_CASE(VK_SUCCESS) EMOVAE_CASE(VK_NOT_READY) EMOVAE_CASE(VK_TIMEOUT)
    EMOVAE_CASE(VK_INCOMPLETE) EMOVAE_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    EMOVAE_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY) EMOVAE_CASE(VK_ERROR_INITIALIZATION_FAILED)
    EMOVAE_CASE(VK_ERROR_DEVICE_LOST) EMOVAE_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    EMOVAE_CASE(VK_ERROR_LAYER_NOT_PRESENT) EMOVAE_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    EMOVAE_CASE(VK_ERROR_FEATURE_NOT_PRESENT) EMOVAE_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    EMOVAE_CASE(VK_ERROR_TOO_MANY_OBJECTS) EMOVAE_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    EMOVAE_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
#undef EMOVAE_CASE
    default: return "VkResult error";
  }
}

namespace {

const char* kNoDriverAdvice =
    "Install a Vulkan driver: 'apt-get install mesa-vulkan-drivers' brings lavapipe (a CPU "
    "Vulkan device); on a GPU machine install its vendor's Vulkan driver. Or use --backend cpu.";

std::string type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

// Lower is preferred: a real GPU before a CPU implementation such as lavapipe.
int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool layer_available(const char* name) {
  uint32_t count = 0;
  vk::vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vk::vkEnumerateInstanceLayerProperties(&count, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

VkInstance create_instance(bool validation) {
  vk::load_global();
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "emovae";
  app.apiVersion = VK_API_VERSION_1_1;
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  // Synchronization validation too: it reports missing barriers between dispatches, copies and
  // submissions, which lavapipe (one dispatch at a time) would never show as wrong results.
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  if (validation) {
    info.pNext = &features;
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = &layer;
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = &extension;
  }
  VkInstance instance = VK_NULL_HANDLE;
  VkResult result = vk::vkCreateInstance(&info, nullptr, &instance);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw Error(std::string("no Vulkan driver was found by the loader. ") + kNoDriverAdvice);
  check(result, "vkCreateInstance");
  vk::load_instance(instance);
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t count = 0;
  check(vk::vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(count);
  check(vk::vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
  if (devices.empty())
    throw Error(std::string("no Vulkan device was found (the loader found no driver that offers one). ") +
                kNoDriverAdvice);
  return devices;
}

DeviceInfo describe(VkPhysicalDevice device, uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vk::vkGetPhysicalDeviceProperties2(device, &props);
  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = type_name(props.properties.deviceType);
  info.is_cpu = props.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  info.driver = std::string(driver.driverName) + " " + driver.driverInfo;
  return info;
}

uint32_t choose_device(const std::vector<VkPhysicalDevice>& devices, std::string request) {
  if (request.empty()) {
    if (const char* env = std::getenv("EMOVAE_DEVICE")) request = env;
  }
  if (!request.empty()) {
    bool numeric = std::all_of(request.begin(), request.end(), [](unsigned char c) { return std::isdigit(c); });
    std::string names;
    for (uint32_t i = 0; i < devices.size(); ++i) {
      DeviceInfo info = describe(devices[i], i);
      names += "\n  " + std::to_string(i) + ": " + info.name + " (" + info.type + ")";
      if (numeric ? std::stoul(request) == i : lower(info.name).find(lower(request)) != std::string::npos)
        return i;
    }
    throw Error("no Vulkan device matches '" + request + "' (by index or name); the devices are:" + names);
  }
  uint32_t best = 0;
  int best_rank = 99;
  for (uint32_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceProperties props;
    vk::vkGetPhysicalDeviceProperties(devices[i], &props);
    if (type_rank(props.deviceType) < best_rank) {
      best_rank = type_rank(props.deviceType);
      best = i;
    }
  }
  return best;
}

}  // namespace

bool Context::validation_available() {
  vk::load_global();
  return layer_available("VK_LAYER_KHRONOS_validation");
}

std::vector<DeviceInfo> Context::list_devices() {
  VkInstance instance = create_instance(false);
  std::vector<DeviceInfo> infos;
  try {
    auto devices = physical_devices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], i));
  } catch (...) {
    vk::vkDestroyInstance(instance, nullptr);
    throw;
  }
  vk::vkDestroyInstance(instance, nullptr);
  return infos;
}

Context::Context(const ContextOptions& options) {
  vk::load_global();
  const char* env = std::getenv("EMOVAE_VALIDATION");
  bool want_validation = options.validation || (env && std::string(env) == "1");
#ifndef NDEBUG
  want_validation = !(env && std::string(env) == "0");  // debug builds validate unless told not to
#endif
  validation_ = want_validation && validation_available();
  const char* memory_env = std::getenv("EMOVAE_VK_MEMORY");
  imitate_discrete_ = options.imitate_discrete_gpu || (memory_env && std::string(memory_env) == "discrete");
  instance_ = create_instance(validation_);
  try {
    if (validation_) {
      VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
      info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                             VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      info.pfnUserCallback = &Context::on_message;
      info.pUserData = this;
      check(vk::vkCreateDebugUtilsMessengerEXT(instance_, &info, nullptr, &messenger_),
            "vkCreateDebugUtilsMessengerEXT");
    }
    auto devices = physical_devices(instance_);
    uint32_t index = choose_device(devices, options.device);
    physical_ = devices[index];
    info_ = describe(physical_, index);
    vk::vkGetPhysicalDeviceProperties(physical_, &properties_);
    vk::vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

    uint32_t family_count = 0;
    vk::vkGetPhysicalDeviceQueueFamilyProperties(physical_, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vk::vkGetPhysicalDeviceQueueFamilyProperties(physical_, &family_count, families.data());
    queue_family_ = family_count;
    for (uint32_t i = 0; i < family_count; ++i)
      if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        queue_family_ = i;
        break;
      }
    if (queue_family_ == family_count) throw Error("Vulkan device '" + info_.name + "' has no compute queue");
    timestamp_bits_ = families[queue_family_].timestampValidBits;  // 0: profiling is refused, training still runs

    // The GEMM's edge blocks fetch texels past the last row of an operand (their results are
    // never stored). Robust buffer access keeps such reads from faulting: they return zero or
    // some value from inside the buffer, never an error.
    VkPhysicalDeviceFeatures supported;
    vk::vkGetPhysicalDeviceFeatures(physical_, &supported);
    if (!supported.robustBufferAccess)
      throw Error("Vulkan device '" + info_.name + "' lacks robustBufferAccess, which the GEMM kernels need");
    VkPhysicalDeviceFeatures features{};
    features.robustBufferAccess = VK_TRUE;
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.pEnabledFeatures = &features;
    check(vk::vkCreateDevice(physical_, &device_info, nullptr, &device_), "vkCreateDevice");
    vk::load_device(device_);
    vk::vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool_info.queueFamilyIndex = queue_family_;
    check(vk::vkCreateCommandPool(device_, &pool_info, nullptr, &pool_), "vkCreateCommandPool");
    VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vk::vkCreateFence(device_, &fence_info, nullptr, &fence_), "vkCreateFence");
    memory_pool_ = std::make_unique<MemoryPool>(*this);
    transfers_ = std::make_unique<Transfers>(*this);
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  if (device_) {
    vk::vkDeviceWaitIdle(device_);
    transfers_.reset();  // its staging buffers come from the pool
    memory_pool_.reset();
    if (fence_) vk::vkDestroyFence(device_, fence_, nullptr);
    if (pool_) vk::vkDestroyCommandPool(device_, pool_, nullptr);
    vk::vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    vk::vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    vk::vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self) {
  auto* context = static_cast<Context*>(self);
  std::lock_guard lock(context->messages_mutex_);
  context->messages_.emplace_back(data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard lock(messages_mutex_);
  return messages_;
}

void Context::clear_validation_messages() {
  std::lock_guard lock(messages_mutex_);
  messages_.clear();
}

std::string Context::describe_memory() const {
  std::string out;
  for (uint32_t h = 0; h < memory_.memoryHeapCount; ++h)
    out += "  heap " + std::to_string(h) + ": " + std::to_string(memory_.memoryHeaps[h].size >> 20) + " MiB" +
           (memory_.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT ? ", device-local" : "") + "\n";
  for (uint32_t t = 0; t < memory_.memoryTypeCount; ++t) {
    const VkMemoryPropertyFlags f = memory_.memoryTypes[t].propertyFlags;
    std::string flags;
    for (auto [bit, name] : {std::pair{VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "device-local"},
                             {VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, "host-visible"},
                             {VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "coherent"},
                             {VK_MEMORY_PROPERTY_HOST_CACHED_BIT, "cached"}})
      if (f & bit) flags += std::string(flags.empty() ? "" : ", ") + name;
    out += "  type " + std::to_string(t) + " (heap " + std::to_string(memory_.memoryTypes[t].heapIndex) + "): " +
           (flags.empty() ? "no host access" : flags) + "\n";
  }
  out += std::string("  tensors in ") +
         (memory_pool_->device_memory_mappable() ? "memory the host maps" : "device memory reached through staging copies") +
         (imitate_discrete_ ? " (imitating a discrete GPU: EMOVAE_VK_MEMORY=discrete)" : "") + "\n";
  return out;
}

void Context::submit_and_wait(VkCommandBuffer commands) const {
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commands;
  check(vk::vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
  check(vk::vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  check(vk::vkResetFences(device_, 1, &fence_), "vkResetFences");
}

}  // namespace emovae::compute
