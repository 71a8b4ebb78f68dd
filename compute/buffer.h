#pragma once
// A VkBuffer with its memory, readable by kernels both as a storage buffer and as a uniform
// texel buffer of vec4 (lavapipe gathers texels ~3x faster than storage-buffer loads).
#include <cstddef>
#include <cstdint>
#include <span>

#include "compute/context.h"

namespace emovae::compute {

enum class MemoryKind {
  Device,  // device-local; host access through staging unless the device-local memory is mappable
  Stream,  // host-visible and coherent: inputs the host rewrites every step, results it reads back
};

class Buffer {
 public:
  Buffer(const Context& context, size_t bytes, MemoryKind kind = MemoryKind::Device);
  ~Buffer();
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkBufferView texel_view() const { return view_; }
  size_t bytes() const { return bytes_; }
  // Host pointer when the memory is mappable, else nullptr.
  void* mapped() const { return mapped_; }

  // Copies bytes in or out at a byte offset; through a staging buffer when not mappable.
  void write(size_t offset, std::span<const std::byte> data);
  void read(size_t offset, std::span<std::byte> data) const;

 private:
  void staged_copy(VkBuffer src, size_t src_offset, VkBuffer dst, size_t dst_offset, size_t bytes) const;
  const Context& context_;
  size_t bytes_;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkBufferView view_ = VK_NULL_HANDLE;
  void* mapped_ = nullptr;
};

}  // namespace emovae::compute
