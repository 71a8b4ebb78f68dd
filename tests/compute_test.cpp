// The Vulkan runtime itself: device selection, errors, barriers, replay and timestamps.
#include <gtest/gtest.h>

#include "compute/buffer.h"
#include "compute/context.h"
#include "compute/kernel.h"
#include "compute/stream.h"
#include "support/backends.h"

namespace emovae {
namespace {

TEST(ComputeTest, DevicesCanBeChosenByIndexAndByName) {
  auto devices = compute::Context::list_devices();
  ASSERT_FALSE(devices.empty());
  compute::Context by_index({"0"});
  EXPECT_EQ(by_index.info().name, devices[0].name);
  std::string part = devices[0].name.substr(0, 4);
  for (auto& ch : part) ch = char(std::toupper(static_cast<unsigned char>(ch)));
  compute::Context by_name({part});  // case-insensitive substring
  EXPECT_EQ(by_name.info().index, 0u);
}

TEST(ComputeTest, TheDefaultPrefersAGpuOverACpuDevice) {
  auto devices = compute::Context::list_devices();
  compute::Context chosen;
  bool any_gpu = false;
  for (auto& d : devices) any_gpu |= !d.is_cpu;
  EXPECT_EQ(chosen.info().is_cpu, !any_gpu) << chosen.info().name;
}

TEST(ComputeTest, AnUnknownDeviceIsAClearErrorListingTheDevices) {
  try {
    compute::Context context({"no-such-device-anywhere"});
    FAIL() << "no error";
  } catch (const compute::Error& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("no-such-device-anywhere"), std::string::npos) << what;
    EXPECT_NE(what.find(compute::Context::list_devices()[0].name), std::string::npos) << what;
  }
  EXPECT_THROW(compute::Context({"99"}), compute::Error);
}

TEST(ComputeTest, TestsRunUnderTheValidationLayers) {
  if (!compute::Context::validation_available())
    GTEST_SKIP() << "VK_LAYER_KHRONOS_validation is not installed (apt-get install vulkan-validationlayers)";
  EXPECT_TRUE(testing::vulkan().context().validation_enabled());
  // A message reaches the test's check: an invalid call the layer reports.
  auto& context = testing::vulkan().context();
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = 0;  // invalid: size must be greater than 0
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  if (vk::vkCreateBuffer(context.device(), &info, nullptr, &buffer) == VK_SUCCESS && buffer)
    vk::vkDestroyBuffer(context.device(), buffer, nullptr);
  EXPECT_FALSE(context.validation_messages().empty());
  context.clear_validation_messages();
}

TEST(ComputeTest, AMissingKernelIsAnErrorNamingIt) {
  auto& context = testing::vulkan().context();
  try {
    compute::Kernel kernel(context, {"no_such_kernel", {}, 0, {}});
    FAIL() << "no error";
  } catch (const compute::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_kernel"), std::string::npos) << e.what();
  }
}

TEST(ComputeTest, BuffersRefuseAccessPastTheirEnd) {
  compute::Buffer buffer(testing::vulkan().context(), 64);
  std::vector<std::byte> data(80);
  EXPECT_THROW(buffer.write(0, data), compute::Error);
  EXPECT_THROW(buffer.read(16, std::span(data).first(64)), compute::Error);
}

TEST(ComputeTest, BarriersOnlyWhereDataDependsOnEarlierDispatches) {
  auto& b = testing::vulkan();
  nn::Tensor v = b.alloc(64, 1), a = b.alloc(4, 1), c = b.alloc(4, 1), d = b.alloc(1, 1);
  b.begin_plan();
  b.segment_sums(v, 16, 1.0f, a);  // writes a
  b.segment_sums(v, 16, 2.0f, c);  // independent of the first: no barrier
  b.segment_sums(a, 4, 1.0f, d);   // reads a: barrier
  b.segment_sums(v, 16, 1.0f, c);  // rewrites c, whose last write the barrier already ordered
  auto plan = b.end_plan();
  EXPECT_EQ(b.stats(plan).dispatches, 4u);
  EXPECT_EQ(b.stats(plan).barriers, 1u);
  b.write(v, std::vector<float>(64, 1.0f));
  b.run(plan);
  EXPECT_EQ(b.read(d), std::vector<float>{64.0f});
  // Replays see new inputs without re-recording, and are timed.
  b.write(v, std::vector<float>(64, 2.0f));
  b.run(plan);
  EXPECT_EQ(b.read(d), std::vector<float>{128.0f});
  EXPECT_GT(b.stats(plan).device_ms, 0.0);
  testing::expect_no_validation_messages();
}

}  // namespace
}  // namespace emovae
