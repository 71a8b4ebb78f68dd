#include "compute/transfers.h"

#include <algorithm>
#include <cstring>

#include "compute/barrier.h"
#include "compute/buffer.h"

namespace emovae::compute {

Transfers::Transfers(const Context& context) : context_(context) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = context.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check(vk::vkAllocateCommandBuffers(context.device(), &alloc, &commands_), "vkAllocateCommandBuffers");
}

Transfers::~Transfers() { vk::vkFreeCommandBuffers(context_.device(), context_.command_pool(), 1, &commands_); }

VkCommandBuffer Transfers::begin() {
  VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vk::vkBeginCommandBuffer(commands_, &info), "vkBeginCommandBuffer");
  entry_barrier(commands_);
  return commands_;
}

void Transfers::submit_and_wait(VkCommandBuffer commands) {
  exit_barrier(commands);
  check(vk::vkEndCommandBuffer(commands), "vkEndCommandBuffer");
  context_.submit_and_wait(commands);
}

void Transfers::write(const Buffer& dst, size_t offset, std::span<const std::byte> data) {
  if (!upload_) upload_ = std::make_unique<Buffer>(context_, kStagingBytes, MemoryUse::Upload);
  for (size_t done = 0; done < data.size(); done += kStagingBytes) {
    const size_t bytes = std::min(kStagingBytes, data.size() - done);
    std::memcpy(upload_->mapped(), data.data() + done, bytes);
    VkCommandBuffer commands = begin();
    VkBufferCopy region{0, offset + done, bytes};
    vk::vkCmdCopyBuffer(commands, upload_->handle(), dst.handle(), 1, &region);
    submit_and_wait(commands);
  }
}

void Transfers::read(const Buffer& src, size_t offset, std::span<std::byte> data) {
  if (!readback_) readback_ = std::make_unique<Buffer>(context_, kStagingBytes, MemoryUse::Readback);
  for (size_t done = 0; done < data.size(); done += kStagingBytes) {
    const size_t bytes = std::min(kStagingBytes, data.size() - done);
    VkCommandBuffer commands = begin();
    VkBufferCopy region{offset + done, 0, bytes};
    vk::vkCmdCopyBuffer(commands, src.handle(), readback_->handle(), 1, &region);
    submit_and_wait(commands);
    std::memcpy(data.data() + done, readback_->mapped(), bytes);
  }
}

void Transfers::zero(const Buffer& dst) {
  VkCommandBuffer commands = begin();
  vk::vkCmdFillBuffer(commands, dst.handle(), 0, VK_WHOLE_SIZE, 0);
  submit_and_wait(commands);
}

}  // namespace emovae::compute
