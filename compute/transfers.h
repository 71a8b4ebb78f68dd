#pragma once
// Copies between the host and device memory the host cannot map, outside command streams:
// setting up (data sets, initial parameters, zeroed buffers) and reading results back
// (checkpoints). One persistent staging buffer each way, reused in chunks; each call records
// its copies into one command buffer and waits for it. Per-step traffic does not come here: it
// is recorded into the plans (Stream::record_copy).
#include <cstddef>
#include <memory>
#include <span>

#include "compute/context.h"

namespace emovae::compute {

class Buffer;

class Transfers {
 public:
  static constexpr size_t kStagingBytes = size_t(8) << 20;
  explicit Transfers(const Context& context);
  ~Transfers();
  Transfers(const Transfers&) = delete;
  Transfers& operator=(const Transfers&) = delete;

  void write(const Buffer& dst, size_t offset, std::span<const std::byte> data);
  void read(const Buffer& src, size_t offset, std::span<std::byte> data);
  void zero(const Buffer& dst);  // vkCmdFillBuffer over the whole buffer

 private:
  VkCommandBuffer begin();
  void submit_and_wait(VkCommandBuffer commands);
  const Context& context_;
  std::unique_ptr<Buffer> upload_, readback_;  // made on first use
  VkCommandBuffer commands_ = VK_NULL_HANDLE;
};

}  // namespace emovae::compute
