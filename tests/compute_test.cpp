// The Vulkan runtime itself: device selection, errors, barriers, replay and timestamps.
#include <gtest/gtest.h>

#include "compute/buffer.h"
#include "compute/context.h"
#include "compute/kernel.h"
#include "compute/stream.h"
#include "compute/transfers.h"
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
  // A message reaches the test's check, from synchronization validation: a dispatch that reads
  // what the one before it wrote, with no barrier between them (recorded, never submitted, so
  // no driver runs the hazard).
  auto& context = testing::vulkan().context();
  compute::Kernel kernel(context, {"segment_sums", {compute::Binding::Storage, compute::Binding::Storage}, 6 * 4, {}, 64});
  compute::Buffer values(context, 64), out(context, 64);
  compute::Stream stream(context);
  const std::vector<uint32_t> push = {0, 1, 0, 1, 4, 0x3f800000u};
  stream.record({&kernel, {{&values, 0, 64}, {&out, 0, 64}}, push});  // no accesses declared: no barrier
  stream.record({&kernel, {{&out, 0, 64}, {&values, 0, 64}}, push});
  stream.finish();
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

// Imitating a discrete GPU: device memory is never mapped; writes, reads (larger than the
// staging buffer) and the zeroing of new buffers go through copies, and give the same bytes.
TEST(ComputeTest, DeviceMemoryTheHostCannotMapIsReachedThroughStaging) {
  compute::ContextOptions options;
  options.imitate_discrete_gpu = true;
  options.validation = true;
  compute::Context context(options);
  EXPECT_FALSE(context.memory().device_memory_mappable());
  const size_t bytes = 2 * compute::Transfers::kStagingBytes + 1000;
  compute::Buffer buffer(context, bytes);
  EXPECT_EQ(buffer.mapped(), nullptr);
  std::vector<std::byte> back(bytes, std::byte{0xff});
  buffer.read(0, back);
  EXPECT_EQ(std::count(back.begin(), back.end(), std::byte{0}), std::ptrdiff_t(bytes));  // zeroed on creation
  std::vector<std::byte> data(bytes);
  for (size_t i = 0; i < bytes; ++i) data[i] = std::byte(i * 7 % 251);
  buffer.write(0, data);
  buffer.read(0, back);
  EXPECT_EQ(back, data);
  std::vector<std::byte> middle(300);
  buffer.read(compute::Transfers::kStagingBytes - 100, middle);
  EXPECT_TRUE(std::equal(middle.begin(), middle.end(), data.begin() + compute::Transfers::kStagingBytes - 100));
  compute::Buffer upload(context, 64, compute::MemoryUse::Upload), readback(context, 64, compute::MemoryUse::Readback);
  EXPECT_NE(upload.mapped(), nullptr);
  EXPECT_NE(readback.mapped(), nullptr);
  for (const auto& message : context.validation_messages()) ADD_FAILURE() << "validation layer: " << message;
}

// Small buffers share the pool's blocks; freed ranges are reused; big ones get memory of their own.
TEST(ComputeTest, BuffersAreSubAllocatedFromFewBlocks) {
  compute::Context context({"", true});
  const auto before = context.memory().reserved_bytes();
  {
    std::vector<std::unique_ptr<compute::Buffer>> small;
    for (int i = 0; i < 200; ++i) small.push_back(std::make_unique<compute::Buffer>(context, 4096 + 16 * i));
    EXPECT_EQ(context.memory().reserved_bytes(), before + compute::MemoryPool::kBlockBytes);
  }
  std::vector<std::unique_ptr<compute::Buffer>> again;
  for (int i = 0; i < 200; ++i) again.push_back(std::make_unique<compute::Buffer>(context, 4096));
  EXPECT_EQ(context.memory().reserved_bytes(), before + compute::MemoryPool::kBlockBytes);  // the freed ranges
  {
    compute::Buffer big(context, compute::MemoryPool::kBlockBytes / 2);
    EXPECT_EQ(context.memory().reserved_bytes(), before + compute::MemoryPool::kBlockBytes * 3 / 2);
  }
  EXPECT_EQ(context.memory().reserved_bytes(), before + compute::MemoryPool::kBlockBytes);  // its own memory, freed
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
