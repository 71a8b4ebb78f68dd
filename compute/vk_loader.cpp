#include "compute/vk_loader.h"

#include <dlfcn.h>

#include "compute/error.h"

namespace emovae::vk {
#define EMOVAE_DEFINE(name) PFN_##name name = nullptr;
EMOVAE_DEFINE(vkGetInstanceProcAddr)
EMOVAE_DEFINE(vkCreateInstance)
EMOVAE_DEFINE(vkEnumerateInstanceLayerProperties)
EMOVAE_DEFINE(vkEnumerateInstanceExtensionProperties)
EMOVAE_VK_INSTANCE_FUNCTIONS(EMOVAE_DEFINE)
EMOVAE_VK_DEVICE_FUNCTIONS(EMOVAE_DEFINE)
#undef EMOVAE_DEFINE

void load_global() {
  if (vkGetInstanceProcAddr) return;
  void* lib = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!lib) lib = dlopen("libvulkan.so", RTLD_NOW | RTLD_LOCAL);
  if (!lib)
    throw compute::Error(
        "the Vulkan loader (libvulkan.so.1) was not found. Install it with "
        "'apt-get install libvulkan1 mesa-vulkan-drivers' (mesa-vulkan-drivers brings lavapipe, a "
        "CPU Vulkan driver), or use --backend cpu");
  vkGetInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
  if (!vkGetInstanceProcAddr) throw compute::Error("libvulkan.so.1 has no vkGetInstanceProcAddr");
#define EMOVAE_LOAD_GLOBAL(name) name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(nullptr, #name));
  EMOVAE_LOAD_GLOBAL(vkCreateInstance)
  EMOVAE_LOAD_GLOBAL(vkEnumerateInstanceLayerProperties)
  EMOVAE_LOAD_GLOBAL(vkEnumerateInstanceExtensionProperties)
#undef EMOVAE_LOAD_GLOBAL
}

void load_instance(VkInstance instance) {
#define EMOVAE_LOAD_INSTANCE(name) name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name));
  EMOVAE_VK_INSTANCE_FUNCTIONS(EMOVAE_LOAD_INSTANCE)
#undef EMOVAE_LOAD_INSTANCE
}

void load_device(VkDevice device) {
#define EMOVAE_LOAD_DEVICE(name)                                                  \
  name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));        \
  if (!name) throw compute::Error("the Vulkan driver does not provide " #name);
  EMOVAE_VK_DEVICE_FUNCTIONS(EMOVAE_LOAD_DEVICE)
#undef EMOVAE_LOAD_DEVICE
}
}  // namespace emovae::vk
