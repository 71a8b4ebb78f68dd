#include "compute/stream.h"

#include <algorithm>

namespace emovae::compute {
namespace {
constexpr uint32_t kSetsPerPool = 256;

bool overlaps(const Access& a, const Access& b) {
  return a.buffer == b.buffer && a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes;
}
}  // namespace

Stream::Stream(const Context& context, bool time_each_dispatch)
    : context_(context), time_each_dispatch_(time_each_dispatch) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = context.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check(vk::vkAllocateCommandBuffers(context.device(), &alloc, &commands_), "vkAllocateCommandBuffers");
  VkQueryPoolCreateInfo query{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  query.queryType = VK_QUERY_TYPE_TIMESTAMP;
  query_count_ = time_each_dispatch ? 2 + kMaxTimedDispatches : 2;
  query.queryCount = query_count_;
  check(vk::vkCreateQueryPool(context.device(), &query, nullptr, &queries_), "vkCreateQueryPool");
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  check(vk::vkCreateFence(context.device(), &fence, nullptr, &fence_), "vkCreateFence");
}

Stream::~Stream() {
  VkDevice device = context_.device();
  if (in_flight_) vk::vkWaitForFences(device, 1, &fence_, VK_TRUE, UINT64_MAX);
  vk::vkDestroyFence(device, fence_, nullptr);
  vk::vkDestroyQueryPool(device, queries_, nullptr);
  for (VkDescriptorPool pool : pools_) vk::vkDestroyDescriptorPool(device, pool, nullptr);
  vk::vkFreeCommandBuffers(device, context_.command_pool(), 1, &commands_);
}

void Stream::begin_if_needed() {
  if (finished_) throw Error("a finished command stream cannot record more dispatches");
  if (recording_) return;
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  check(vk::vkBeginCommandBuffer(commands_, &begin), "vkBeginCommandBuffer");
  vk::vkCmdResetQueryPool(commands_, queries_, 0, query_count_);
  vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  recording_ = true;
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
                  std::to_string(i) + " is outside 1.." + std::to_string(limits.maxComputeWorkGroupCount[i]));
  if (time_each_dispatch_ && dispatches_ == kMaxTimedDispatches)
    throw Error("a timed command stream holds at most " + std::to_string(kMaxTimedDispatches) + " dispatches");
  begin_if_needed();

  // Descriptor sets are allocated and written at record time, so replays only submit.
  if (sets_left_ == 0) {
    VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 8},
                                     {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * 8},
                                     {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, kSetsPerPool * 2}};
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = kSetsPerPool;
    info.poolSizeCount = 3;
    info.pPoolSizes = sizes;
    check(vk::vkCreateDescriptorPool(context_.device(), &info, nullptr, &pool_), "vkCreateDescriptorPool");
    pools_.push_back(pool_);
    sets_left_ = kSetsPerPool;
  }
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
      infos[i] = {d.bindings[i]->handle(), 0, VK_WHOLE_SIZE};
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &infos[i];
    } else {
      views[i] = d.bindings[i]->texel_view();
      writes[i].descriptorType = descriptor_type(spec.bindings[i]);
      writes[i].pTexelBufferView = &views[i];
    }
  }
  vk::vkUpdateDescriptorSets(context_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

  bool hazard = false;
  for (const Access& a : d.accesses)
    for (const Access& p : pending_)
      if ((a.write || p.write) && overlaps(a, p)) hazard = true;
  if (hazard) {
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vk::vkCmdPipelineBarrier(commands_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                             0, 1, &barrier, 0, nullptr, 0, nullptr);
    pending_.clear();
    ++barriers_;
  }
  pending_.insert(pending_.end(), d.accesses.begin(), d.accesses.end());

  if (bound_ != d.kernel) {
    vk::vkCmdBindPipeline(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, d.kernel->pipeline());
    bound_ = d.kernel;
  }
  vk::vkCmdBindDescriptorSets(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, d.kernel->layout(), 0, 1, &set, 0, nullptr);
  if (!d.push.empty())
    vk::vkCmdPushConstants(commands_, d.kernel->layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                           static_cast<uint32_t>(d.push.size() * 4), d.push.data());
  vk::vkCmdDispatch(commands_, d.groups[0], d.groups[1], d.groups[2]);
  if (time_each_dispatch_)
    vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 2 + uint32_t(dispatches_));
  ++dispatches_;
}

void Stream::finish() {
  begin_if_needed();
  // Host reads after the fence see shader writes: make them available to the host.
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vk::vkCmdPipelineBarrier(commands_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                           &barrier, 0, nullptr, 0, nullptr);
  vk::vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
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

double Stream::last_milliseconds() const {
  uint64_t stamps[2] = {0, 0};
  VkResult r = vk::vkGetQueryPoolResults(context_.device(), queries_, 0, 2, sizeof(stamps), stamps, sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT);
  if (r != VK_SUCCESS) return 0.0;
  return double(stamps[1] - stamps[0]) * context_.properties().limits.timestampPeriod * 1e-6;
}

std::vector<double> Stream::dispatch_milliseconds() const {
  if (!time_each_dispatch_ || dispatches_ == 0) return {};
  std::vector<uint64_t> stamps(2 + dispatches_);
  VkResult r = vk::vkGetQueryPoolResults(context_.device(), queries_, 0, uint32_t(stamps.size()),
                                         stamps.size() * sizeof(uint64_t), stamps.data(), sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT);
  if (r != VK_SUCCESS) return {};
  const double period_ms = context_.properties().limits.timestampPeriod * 1e-6;
  std::vector<double> ms(dispatches_);
  for (size_t i = 0; i < dispatches_; ++i) ms[i] = double(stamps[2 + i] - stamps[i == 0 ? 0 : 1 + i]) * period_ms;
  return ms;
}

}  // namespace emovae::compute
