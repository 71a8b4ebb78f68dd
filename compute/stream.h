#pragma once
// A command stream (a plan's recording): dispatches and buffer copies recorded once into a
// command buffer, replayed as often as needed. It opens with a barrier on everything queued
// before it (so a replay sees what the previous one wrote, and replays can be queued back to
// back), inserts a memory barrier exactly where a command touches a byte range that an earlier
// command since the last barrier wrote (or writes one it read), and ends with its writes made
// visible to the host.
#include <cstdint>
#include <span>
#include <vector>

#include "compute/buffer.h"
#include "compute/kernel.h"

namespace emovae::compute {

// One byte range of a buffer that a command reads or writes.
struct Access {
  const Buffer* buffer;
  size_t offset;
  size_t bytes;
  bool write;
};

// What one binding of a dispatch names: a storage buffer binds [offset, offset + range) of its
// buffer (offset a multiple of minStorageBufferOffsetAlignment); texel bindings bind the
// buffer's whole texel view.
struct Bound {
  const Buffer* buffer;
  size_t offset = 0;
  size_t range = 0;  // storage bindings only
};

struct Dispatch {
  const Kernel* kernel;
  std::vector<Bound> bindings;   // one per binding of the kernel, in order
  std::vector<uint32_t> push;    // push constants, as 32-bit words
  uint32_t groups[3] = {1, 1, 1};
  std::vector<Access> accesses;  // what it reads and writes, for barriers
};

class Stream {
 public:
  // time_each_command: a timestamp after every command (at most kMaxTimedCommands); refused
  // where the queue has no timestamps.
  explicit Stream(const Context& context, bool time_each_command = false);
  static constexpr uint32_t kMaxTimedCommands = 4096;
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;

  // Recording. Workgroup counts and binding ranges are checked against the device's limits.
  void record(const Dispatch& dispatch);
  void record_copy(const Buffer& src, size_t src_offset, const Buffer& dst, size_t dst_offset, size_t bytes);
  void finish();  // ends recording; the stream can then be submitted any number of times

  void submit();  // starts a replay and returns at once
  void wait();    // waits for the replay in flight; no-op if none

  size_t command_count() const { return commands_recorded_; }
  size_t dispatch_count() const { return dispatches_; }
  size_t barrier_count() const { return barriers_; }
  // Device time of the last finished replay, from timestamps around the whole stream (0 where
  // the queue has no timestamps).
  double last_milliseconds() const;
  // Device time of each command of the last replay, in record order (empty unless timed); a
  // barrier's wait counts toward the command after it.
  std::vector<double> command_milliseconds() const;

 private:
  void begin_if_needed();
  // Records a barrier if `accesses` conflict with those since the last one.
  void order_after_pending(const std::vector<Access>& accesses);
  void stamp_command();
  double ticks_to_ms(uint64_t from, uint64_t to) const;
  const Context& context_;
  VkCommandBuffer commands_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> pools_;
  uint32_t sets_left_ = 0;
  VkQueryPool queries_ = VK_NULL_HANDLE;  // 0: start, 1: end, 2 + i: after command i
  uint32_t query_count_ = 0;
  VkFence fence_ = VK_NULL_HANDLE;
  bool recording_ = false;
  bool finished_ = false;
  bool in_flight_ = false;
  bool time_each_command_ = false;
  const Kernel* bound_ = nullptr;
  size_t commands_recorded_ = 0;
  size_t dispatches_ = 0;
  size_t barriers_ = 0;
  std::vector<Access> pending_;  // accesses since the last barrier
};

}  // namespace emovae::compute
