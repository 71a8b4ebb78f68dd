#include "compute/buffer.h"

#include <cstring>
#include <memory>

namespace emovae::compute {
namespace {

struct RawBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
};

// Texel views are vec4: every buffer is a whole number of vec4s.
size_t padded(size_t bytes) { return ((bytes == 0 ? 16 : bytes) + 15) / 16 * 16; }

RawBuffer create_raw(const Context& context, size_t bytes, VkBufferUsageFlags usage,
                     VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  RawBuffer raw;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = bytes;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vk::vkCreateBuffer(context.device(), &info, nullptr, &raw.buffer), "vkCreateBuffer");
  VkMemoryRequirements req;
  vk::vkGetBufferMemoryRequirements(context.device(), raw.buffer, &req);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = context.memory_type(req.memoryTypeBits, required, preferred);
  VkResult result = vk::vkAllocateMemory(context.device(), &alloc, nullptr, &raw.memory);
  if (result != VK_SUCCESS) {
    vk::vkDestroyBuffer(context.device(), raw.buffer, nullptr);
    throw Error("allocating a buffer of " + std::to_string(bytes) + " bytes failed: " + result_name(result));
  }
  check(vk::vkBindBufferMemory(context.device(), raw.buffer, raw.memory, 0), "vkBindBufferMemory");
  VkMemoryPropertyFlags flags = context.memory_properties().memoryTypes[alloc.memoryTypeIndex].propertyFlags;
  constexpr VkMemoryPropertyFlags kMappable = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  if ((flags & kMappable) == kMappable)
    check(vk::vkMapMemory(context.device(), raw.memory, 0, VK_WHOLE_SIZE, 0, &raw.mapped), "vkMapMemory");
  return raw;
}

void destroy_raw(const Context& context, RawBuffer& raw) {
  if (raw.buffer) vk::vkDestroyBuffer(context.device(), raw.buffer, nullptr);
  if (raw.memory) vk::vkFreeMemory(context.device(), raw.memory, nullptr);
  raw = {};
}

}  // namespace

Buffer::Buffer(const Context& context, size_t bytes, MemoryKind kind) : context_(context), bytes_(padded(bytes)) {
  const auto& limits = context.properties().limits;
  if (bytes_ / 16 > limits.maxTexelBufferElements)
    throw Error("a buffer of " + std::to_string(bytes) + " bytes exceeds the device's texel buffer limit of " +
                std::to_string(limits.maxTexelBufferElements) + " vec4 elements");
  VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                             VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT |
                             VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  RawBuffer raw = kind == MemoryKind::Device
                      ? create_raw(context, bytes_, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                   VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                      : create_raw(context, bytes_, usage,
                                   VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                   VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  buffer_ = raw.buffer;
  memory_ = raw.memory;
  mapped_ = raw.mapped;
  VkBufferViewCreateInfo view{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  view.buffer = buffer_;
  view.format = VK_FORMAT_R32G32B32A32_SFLOAT;
  view.range = VK_WHOLE_SIZE;
  VkResult result = vk::vkCreateBufferView(context.device(), &view, nullptr, &view_);
  if (result != VK_SUCCESS) {
    destroy_raw(context, raw);
    throw Error(std::string("vkCreateBufferView failed: ") + result_name(result));
  }
  if (mapped_) std::memset(mapped_, 0, bytes_);
}

Buffer::~Buffer() {
  if (view_) vk::vkDestroyBufferView(context_.device(), view_, nullptr);
  RawBuffer raw{buffer_, memory_, mapped_};
  destroy_raw(context_, raw);
}

void Buffer::staged_copy(VkBuffer src, size_t src_offset, VkBuffer dst, size_t dst_offset, size_t bytes) const {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = context_.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer commands;
  check(vk::vkAllocateCommandBuffers(context_.device(), &alloc, &commands), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk::vkBeginCommandBuffer(commands, &begin);
  VkBufferCopy region{src_offset, dst_offset, bytes};
  vk::vkCmdCopyBuffer(commands, src, dst, 1, &region);
  vk::vkEndCommandBuffer(commands);
  context_.submit_and_wait(commands);
  vk::vkFreeCommandBuffers(context_.device(), context_.command_pool(), 1, &commands);
}

void Buffer::write(size_t offset, std::span<const std::byte> data) {
  if (offset + data.size() > bytes_)
    throw Error("buffer write of " + std::to_string(data.size()) + " bytes at offset " + std::to_string(offset) +
                " exceeds the buffer's " + std::to_string(bytes_) + " bytes");
  if (data.empty()) return;
  if (mapped_) {
    std::memcpy(static_cast<std::byte*>(mapped_) + offset, data.data(), data.size());
    return;
  }
  RawBuffer staging = create_raw(context_, data.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0);
  std::memcpy(staging.mapped, data.data(), data.size());
  try {
    staged_copy(staging.buffer, 0, buffer_, offset, data.size());
  } catch (...) {
    destroy_raw(context_, staging);
    throw;
  }
  destroy_raw(context_, staging);
}

void Buffer::read(size_t offset, std::span<std::byte> data) const {
  if (offset + data.size() > bytes_)
    throw Error("buffer read of " + std::to_string(data.size()) + " bytes at offset " + std::to_string(offset) +
                " exceeds the buffer's " + std::to_string(bytes_) + " bytes");
  if (data.empty()) return;
  if (mapped_) {
    std::memcpy(data.data(), static_cast<const std::byte*>(mapped_) + offset, data.size());
    return;
  }
  RawBuffer staging = create_raw(context_, data.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                 VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  try {
    staged_copy(buffer_, offset, staging.buffer, 0, data.size());
    std::memcpy(data.data(), staging.mapped, data.size());
  } catch (...) {
    destroy_raw(context_, staging);
    throw;
  }
  destroy_raw(context_, staging);
}

}  // namespace emovae::compute
