#pragma once
// A VkBuffer bound to memory from the context's pool. Buffers that kernels use can also be read
// as a uniform texel buffer of vec4 (lavapipe gathers texels ~3x faster than storage-buffer
// loads; GPUs read them through the texture path). Contents start zeroed.
#include <cstddef>
#include <cstdint>
#include <span>

#include "compute/context.h"
#include "compute/memory.h"

namespace emovae::compute {

class Buffer {
 public:
  Buffer(const Context& context, size_t bytes, MemoryUse use = MemoryUse::Device);
  ~Buffer();
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkBufferView texel_view() const { return view_; }  // none for upload staging
  size_t bytes() const { return bytes_; }
  MemoryUse use() const { return use_; }
  // Host address when the host maps this buffer's memory, else nullptr.
  void* mapped() const { return allocation_.mapped; }

  // Copies bytes in or out at a byte offset, at once: through the mapping, or through the
  // context's staging buffer and a submission that waits (after any work already queued).
  void write(size_t offset, std::span<const std::byte> data);
  void read(size_t offset, std::span<std::byte> data) const;

 private:
  void check_range(const char* what, size_t offset, size_t bytes) const;
  const Context& context_;
  size_t bytes_;
  MemoryUse use_;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  Allocation allocation_;
  VkBufferView view_ = VK_NULL_HANDLE;
};

}  // namespace emovae::compute
