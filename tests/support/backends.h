#pragma once
// Backends shared by the tests of one binary (Vulkan pipelines are compiled once), and the
// checks every Vulkan test ends with.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "host/nn/cpu_backend.h"
#include "host/nn/vulkan_backend.h"

namespace emovae::testing {

nn::CpuBackend& cpu();
// The CPU backend with Eigen's products, where cpu() takes the system's BLAS (nn/blas.h); the
// same backend as cpu() where no BLAS is found.
nn::CpuBackend& cpu_eigen();
// The Vulkan backend on the default device, validation layers on where installed.
nn::VulkanBackend& vulkan();
// The same with the other GEMM kernel, shared-memory tiles (what a GPU gets by default).
nn::VulkanBackend& vulkan_shared_tiles();

// Fails the current test if the validation layers reported anything since the last call (on
// either Vulkan backend).
void expect_no_validation_messages();

std::vector<float> uniform_values(size_t count, float low, float high, uint32_t seed);

// A tensor of the given shape on `backend`, filled with `values`.
nn::Tensor tensor_with(nn::Backend& backend, uint32_t groups, uint32_t rows, uint32_t cols,
                       const std::vector<float>& values);

}  // namespace emovae::testing
