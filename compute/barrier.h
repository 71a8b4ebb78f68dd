#pragma once
// The global memory barriers of command streams and transfers. Kernels and copies of this
// project touch buffers only, so one VkMemoryBarrier per dependency is exact enough.
#include "compute/vk_loader.h"

namespace emovae::compute {

constexpr VkPipelineStageFlags kWorkStages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kWorkWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kWorkAccesses =
    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;

inline void memory_barrier(VkCommandBuffer commands, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                           VkPipelineStageFlags dst_stages, VkAccessFlags dst_access) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  vk::vkCmdPipelineBarrier(commands, src_stages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

// At the top of every submission: what earlier submissions on the queue wrote (a previous step's
// parameters, a copy) is visible to this one, and this one's writes wait for their reads.
inline void entry_barrier(VkCommandBuffer commands) {
  memory_barrier(commands, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_MEMORY_READ_BIT,
                 kWorkStages, kWorkAccesses);
}

// At the end of every submission: its writes are visible to the host once its fence signals.
inline void exit_barrier(VkCommandBuffer commands) {
  memory_barrier(commands, kWorkStages, kWorkWrites, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

// Between two commands of one submission where the later touches what the earlier wrote (or
// writes what it read).
inline void work_barrier(VkCommandBuffer commands) {
  memory_barrier(commands, kWorkStages, kWorkWrites, kWorkStages, kWorkAccesses);
}

}  // namespace emovae::compute
