#include "compute/stream.h"

#include <algorithm>

#include "compute/barrier.h"

namespace emovae::compute {
namespace {
constexpr uint32_t kSetsPerPool = 256;
constexpr uint32_t kDescriptorsPerSet = 8;  // of each type, at most (Adam: 4 texel, 3 image, 1 storage)

bool overlaps(const Access& a, const Access& b) {
  return a.buffer == b.buffer && a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes;
}
}  // namespace

Stream::Stream(const Context& context, bool time_each_command)
    : context_(context), time_each_command_(time_each_command) {
  if (time_each_command && context.timestamp_valid_bits() == 0)
    throw Error("Vulkan device '" + context.info().name + "' has no timestamps on its compute queue: it cannot profile");
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = context.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check(vk::vkAllocateCommandBuffers(context.device(), &alloc, &commands_), "vkAllocateCommandBuffers");
  if (context.timestamp_valid_bits() > 0) {
    VkQueryPoolCreateInfo query{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    query.queryType = VK_QUERY_TYPE_TIMESTAMP;
    query_count_ = time_each_command ? 2 + kMaxTimedCommands : 2;
    query.queryCount = query_count_;
    check(vk::vkCreateQueryPool(context.device(), &query, nullptr, &queries_), "vkCreateQueryPool");
  }
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  check(vk::vkCreateFence(context.device(), &fence, nullptr, &fence_), "vkCreateFence");
}

Stream::~Stream() {
  VkDevice device = context_.device();
  if (in_flight_) vk::vkWaitForFences(device, 1, &fence_, VK_TRUE, UINT64_MAX);
  vk::vkDestroyFence(device, fence_, nullptr);
  if (queries_) vk::vkDestroyQueryPool(device, queries_, nullptr);
  for (VkDescriptorPool pool : pools_) vk::vkDestroyDescriptorPool(device, pool, nullptr);
  vk::vkFreeCommandBuffers(device, context_.command_pool(), 1, &commands_);
}

void Stream::begin_if_needed() {
  if (finished_) throw Error("a finished command stream cannot record more commands");
  if (recording_) return;
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  check(vk::vkBeginCommandBuffer(commands_, &begin), "vkBeginCommandBuffer");
  if (queries_) {
    vk::vkCmdResetQueryPool(commands_, queries_, 0, query_count_);
    vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  }
  entry_barrier(commands_);
  recording_ = true;
}

void Stream::order_after_pending(const std::vector<Access>& accesses) {
  bool hazard = false;
  for (const Access& a : accesses)
    for (const Access& p : pending_)
      if ((a.write || p.write) && overlaps(a, p)) hazard = true;
  if (hazard) {
    work_barrier(commands_);
    pending_.clear();
    ++barriers_;
  }
  pending_.insert(pending_.end(), accesses.begin(), accesses.end());
}

void Stream::stamp_command() {
  if (time_each_command_) {
    if (commands_recorded_ == kMaxTimedCommands)
      throw Error("a timed command stream holds at most " + std::to_string(kMaxTimedCommands) + " commands");
    vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 2 + uint32_t(commands_recorded_));
  }
  ++commands_recorded_;
}

void Stream::record(const Dispatch& d) {
  const KernelSpec& spec = d.kernel->spec();
  if (d.bindings.size() != spec.bindings.size())
    throw Error("kernel " + spec.name + " takes " + std::to_string(spec.bindings.size()) + " buffers, got " +
                std::to_string(d.bindings.size()));
  if (d.push.size() * 4 != spec.push_constant_bytes)
    throw Error("kernel " + spec.name + " takes " + std::to_string(spec.push_constant_bytes) +
                " bytes of push constants, got " + std::to_string(d.push.size() * 4));
  const auto& limits = context_.properties().limits;
  for (int i = 0; i < 3; ++i)
    if (d.groups[i] == 0 || d.groups[i] > limits.maxComputeWorkGroupCount[i])
      throw Error("kernel " + spec.name + ": workgroup count " + std::to_string(d.groups[i]) + " on axis " +
                  std::to_string(i) + " is outside 1.." + std::to_string(limits.maxComputeWorkGroupCount[i]) +
                  " (maxComputeWorkGroupCount)");
  for (size_t i = 0; i < d.bindings.size(); ++i)
    if (spec.bindings[i] == Binding::Storage) {
      const Bound& b = d.bindings[i];
      if (b.range > limits.maxStorageBufferRange)
        throw Error("kernel " + spec.name + ": binding " + std::to_string(i) + " needs " + std::to_string(b.range) +
                    " bytes of one buffer; the device binds at most " + std::to_string(limits.maxStorageBufferRange) +
                    " (maxStorageBufferRange)");
      if (b.offset % limits.minStorageBufferOffsetAlignment || b.range == 0 || b.offset + b.range > b.buffer->bytes())
        throw Error("kernel " + spec.name + ": binding " + std::to_string(i) + " names bytes [" +
                    std::to_string(b.offset) + ", " + std::to_string(b.offset + b.range) + ") of a buffer of " +
                    std::to_string(b.buffer->bytes()) + " bytes, not an aligned range inside it");
    } else if (!d.bindings[i].buffer->texel_view()) {
      throw Error("kernel " + spec.name + ": binding " + std::to_string(i) + " is a texel binding of a staging buffer");
    }
  begin_if_needed();

  // Descriptor sets are allocated and written at record time, so replays only submit.
  if (sets_left_ == 0) {
    VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * kDescriptorsPerSet},
                                     {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * kDescriptorsPerSet},
                                     {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, kSetsPerPool * kDescriptorsPerSet}};
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = kSetsPerPool;
    info.poolSizeCount = 3;
    info.pPoolSizes = sizes;
    check(vk::vkCreateDescriptorPool(context_.device(), &info, nullptr, &pool_), "vkCreateDescriptorPool");
    pools_.push_back(pool_);
    sets_left_ = kSetsPerPool;
  }
  if (spec.bindings.size() > kDescriptorsPerSet)
    throw Error("kernel " + spec.name + " has more than " + std::to_string(kDescriptorsPerSet) + " bindings");
  VkDescriptorSetLayout layout = d.kernel->set_layout();
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  alloc.descriptorPool = pool_;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &layout;
  VkDescriptorSet set;
  check(vk::vkAllocateDescriptorSets(context_.device(), &alloc, &set), "vkAllocateDescriptorSets");
  --sets_left_;
  std::vector<VkDescriptorBufferInfo> infos(d.bindings.size());
  std::vector<VkBufferView> views(d.bindings.size());
  std::vector<VkWriteDescriptorSet> writes(d.bindings.size());
  for (uint32_t i = 0; i < d.bindings.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    if (spec.bindings[i] == Binding::Storage) {
      infos[i] = {d.bindings[i].buffer->handle(), d.bindings[i].offset, d.bindings[i].range};
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &infos[i];
    } else {
      views[i] = d.bindings[i].buffer->texel_view();
      writes[i].descriptorType = descriptor_type(spec.bindings[i]);
      writes[i].pTexelBufferView = &views[i];
    }
  }
  vk::vkUpdateDescriptorSets(context_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

  order_after_pending(d.accesses);
  if (bound_ != d.kernel) {
    vk::vkCmdBindPipeline(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, d.kernel->pipeline());
    bound_ = d.kernel;
  }
  vk::vkCmdBindDescriptorSets(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, d.kernel->layout(), 0, 1, &set, 0, nullptr);
  if (!d.push.empty())
    vk::vkCmdPushConstants(commands_, d.kernel->layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                           static_cast<uint32_t>(d.push.size() * 4), d.push.data());
  vk::vkCmdDispatch(commands_, d.groups[0], d.groups[1], d.groups[2]);
  ++dispatches_;
  stamp_command();
}

void Stream::record_copy(const Buffer& src, size_t src_offset, const Buffer& dst, size_t dst_offset, size_t bytes) {
  if (bytes == 0 || src_offset + bytes > src.bytes() || dst_offset + bytes > dst.bytes())
    throw Error("a copy of " + std::to_string(bytes) + " bytes reaches past its source or destination buffer");
  begin_if_needed();
  order_after_pending({{&src, src_offset, bytes, false}, {&dst, dst_offset, bytes, true}});
  VkBufferCopy region{src_offset, dst_offset, bytes};
  vk::vkCmdCopyBuffer(commands_, src.handle(), dst.handle(), 1, &region);
  stamp_command();
}

void Stream::finish() {
  begin_if_needed();
  exit_barrier(commands_);
  if (queries_) vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
  check(vk::vkEndCommandBuffer(commands_), "vkEndCommandBuffer");
  recording_ = false;
  finished_ = true;
}

void Stream::submit() {
  if (!finished_) finish();
  if (in_flight_) wait();
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commands_;
  check(vk::vkQueueSubmit(context_.queue(), 1, &submit, fence_), "vkQueueSubmit");
  in_flight_ = true;
}

void Stream::wait() {
  if (!in_flight_) return;
  check(vk::vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  check(vk::vkResetFences(context_.device(), 1, &fence_), "vkResetFences");
  in_flight_ = false;
}

// Timestamps hold timestamp_valid_bits() bits and wrap: the difference is taken modulo 2^bits.
double Stream::ticks_to_ms(uint64_t from, uint64_t to) const {
  const uint32_t bits = context_.timestamp_valid_bits();
  const uint64_t mask = bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
  return double((to - from) & mask) * context_.properties().limits.timestampPeriod * 1e-6;
}

double Stream::last_milliseconds() const {
  if (!queries_) return 0.0;
  uint64_t stamps[2] = {0, 0};
  VkResult r = vk::vkGetQueryPoolResults(context_.device(), queries_, 0, 2, sizeof(stamps), stamps, sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT);
  return r == VK_SUCCESS ? ticks_to_ms(stamps[0], stamps[1]) : 0.0;
}

std::vector<double> Stream::command_milliseconds() const {
  if (!time_each_command_ || commands_recorded_ == 0) return {};
  std::vector<uint64_t> stamps(2 + commands_recorded_);
  VkResult r = vk::vkGetQueryPoolResults(context_.device(), queries_, 0, uint32_t(stamps.size()),
                                         stamps.size() * sizeof(uint64_t), stamps.data(), sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT);
  if (r != VK_SUCCESS) return {};
  std::vector<double> ms(commands_recorded_);
  for (size_t i = 0; i < commands_recorded_; ++i) ms[i] = ticks_to_ms(stamps[i == 0 ? 0 : 1 + i], stamps[2 + i]);
  return ms;
}

}  // namespace emovae::compute
