#include "compute/buffer.h"

#include <cstring>

#include "compute/transfers.h"

namespace emovae::compute {
namespace {
// Texel views are vec4: every buffer is a whole number of vec4s.
size_t padded(size_t bytes) { return ((bytes == 0 ? 16 : bytes) + 15) / 16 * 16; }
}  // namespace

Buffer::Buffer(const Context& context, size_t bytes, MemoryUse use) : context_(context), bytes_(padded(bytes)), use_(use) {
  const auto& limits = context.properties().limits;
  const bool texels = use != MemoryUse::Upload;
  if (texels && bytes_ / 16 > limits.maxTexelBufferElements)
    throw Error("a buffer of " + std::to_string(bytes) + " bytes exceeds the device's texel buffer limit of " +
                std::to_string(limits.maxTexelBufferElements) + " vec4 elements (maxTexelBufferElements)");
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = bytes_;
  info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  if (texels)
    info.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                  VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vk::vkCreateBuffer(context.device(), &info, nullptr, &buffer_), "vkCreateBuffer");
  try {
    VkMemoryRequirements req;
    vk::vkGetBufferMemoryRequirements(context.device(), buffer_, &req);
    allocation_ = context.memory().allocate(req, use);
    check(vk::vkBindBufferMemory(context.device(), buffer_, allocation_.memory, allocation_.offset), "vkBindBufferMemory");
    if (texels) {
      VkBufferViewCreateInfo view{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
      view.buffer = buffer_;
      view.format = VK_FORMAT_R32G32B32A32_SFLOAT;
      view.range = VK_WHOLE_SIZE;
      check(vk::vkCreateBufferView(context.device(), &view, nullptr, &view_), "vkCreateBufferView");
    }
    if (mapped()) std::memset(mapped(), 0, bytes_);
    else context.transfers().zero(*this);
  } catch (...) {
    if (view_) vk::vkDestroyBufferView(context.device(), view_, nullptr);
    vk::vkDestroyBuffer(context.device(), buffer_, nullptr);
    context.memory().free(allocation_);
    throw;
  }
}

Buffer::~Buffer() {
  if (view_) vk::vkDestroyBufferView(context_.device(), view_, nullptr);
  vk::vkDestroyBuffer(context_.device(), buffer_, nullptr);
  context_.memory().free(allocation_);
}

void Buffer::check_range(const char* what, size_t offset, size_t bytes) const {
  if (offset + bytes > bytes_)
    throw Error(std::string("buffer ") + what + " of " + std::to_string(bytes) + " bytes at offset " +
                std::to_string(offset) + " exceeds the buffer's " + std::to_string(bytes_) + " bytes");
}

void Buffer::write(size_t offset, std::span<const std::byte> data) {
  check_range("write", offset, data.size());
  if (data.empty()) return;
  if (mapped()) std::memcpy(static_cast<std::byte*>(mapped()) + offset, data.data(), data.size());
  else context_.transfers().write(*this, offset, data);
}

void Buffer::read(size_t offset, std::span<std::byte> data) const {
  check_range("read", offset, data.size());
  if (data.empty()) return;
  if (mapped()) std::memcpy(data.data(), static_cast<const std::byte*>(mapped()) + offset, data.size());
  else context_.transfers().read(*this, offset, data);
}

}  // namespace emovae::compute
