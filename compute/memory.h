#pragma once
// Device memory for buffers. Each use gets the memory type that suits it, chosen by type and
// heap: on a discrete GPU, tensors go to device-local memory the host cannot map (the
// host-visible device-local type is often a separate ~256 MiB heap), on a CPU or integrated
// device to memory the host can map (no copies needed there). Memory is sub-allocated from a
// few large blocks (drivers limit and slow down many small allocations); an allocation that
// fails on one type is tried on the next.
#include <cstdint>
#include <string>
#include <vector>

#include "compute/error.h"
#include "compute/vk_loader.h"

namespace emovae::compute {

class Context;

enum class MemoryUse {
  Device,    // read and written by kernels; the host reaches it by mapping or through staging
  Upload,    // written by the host, read by copies into device memory (staging)
  Readback,  // written by kernels, read by the host (host-cached where the device offers it)
};

const char* to_string(MemoryUse use);

struct Allocation {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host address of `offset` when the host may map this memory
  uint32_t type = 0;
  size_t block = 0;
};

class MemoryPool {
 public:
  static constexpr VkDeviceSize kBlockBytes = VkDeviceSize(64) << 20;
  explicit MemoryPool(const Context& context);
  ~MemoryPool();
  MemoryPool(const MemoryPool&) = delete;
  MemoryPool& operator=(const MemoryPool&) = delete;

  // Memory for a buffer with these requirements. Throws compute::Error naming the size, the
  // use and the heaps tried when no type can hold it.
  Allocation allocate(const VkMemoryRequirements& requirements, MemoryUse use);
  void free(const Allocation& allocation);

  // Whether the host maps device memory directly (CPU and integrated devices, unless the
  // context imitates a discrete GPU).
  bool device_memory_mappable() const;
  // The memory types a use tries, best first.
  std::vector<uint32_t> candidate_types(uint32_t type_bits, MemoryUse use) const;
  VkDeviceSize reserved_bytes() const;  // in blocks, all types together

 private:
  struct Range {
    VkDeviceSize offset, size;
  };
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    uint32_t type = 0;
    bool mappable = false;  // allocations from it get host addresses
    void* mapped = nullptr;
    bool dedicated = false;     // one allocation of its own
    std::vector<Range> free;    // sorted by offset, coalesced
  };
  bool maps(uint32_t type, MemoryUse use) const;
  bool place(Block& block, VkDeviceSize size, VkDeviceSize alignment, Allocation& out, size_t index);
  VkResult new_block(uint32_t type, VkDeviceSize size, bool mappable, bool dedicated, size_t& index);

  const Context& context_;
  std::vector<Block> blocks_;  // freed dedicated blocks leave an empty entry (indices stay)
};

}  // namespace emovae::compute
