#pragma once
#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace emovae::compute {

// Every failure of the Vulkan runtime: what was attempted, and the VkResult where there is one.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* result_name(VkResult result);

inline void check(VkResult result, const char* what) {
  if (result != VK_SUCCESS) throw Error(std::string(what) + " failed: " + result_name(result));
}

}  // namespace emovae::compute
