#pragma once
// A command stream: dispatches recorded once into a command buffer, with a memory barrier
// inserted exactly where a dispatch touches a byte range that an earlier dispatch since the
// last barrier wrote (or writes one it read), then replayed as often as needed.
#include <cstdint>
#include <span>
#include <vector>

#include "compute/buffer.h"
#include "compute/kernel.h"

namespace emovae::compute {

// One byte range of a buffer that a dispatch reads or writes.
struct Access {
  const Buffer* buffer;
  size_t offset;
  size_t bytes;
  bool write;
};

struct Dispatch {
  const Kernel* kernel;
  std::vector<const Buffer*> bindings;  // one per binding of the kernel, in order
  std::vector<uint32_t> push;           // push constants, as 32-bit words
  uint32_t groups[3] = {1, 1, 1};
  std::vector<Access> accesses;         // what it reads and writes, for barriers
};

class Stream {
 public:
  // time_each_dispatch: a timestamp after every dispatch (at most kMaxTimedDispatches).
  explicit Stream(const Context& context, bool time_each_dispatch = false);
  static constexpr uint32_t kMaxTimedDispatches = 4096;
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;

  // Recording. Workgroup counts are checked against the device's limits.
  void record(const Dispatch& dispatch);
  void finish();  // ends recording; the stream can then be submitted any number of times

  void submit();  // starts a replay and returns at once
  void wait();    // waits for the replay in flight; no-op if none
  void run() { submit(); wait(); }

  size_t dispatch_count() const { return dispatches_; }
  size_t barrier_count() const { return barriers_; }
  // Device time of the last finished replay, from timestamps around the whole stream.
  double last_milliseconds() const;
  // Device time of each dispatch of the last replay, in record order (empty unless timed); a
  // barrier's wait counts toward the dispatch after it.
  std::vector<double> dispatch_milliseconds() const;

 private:
  void begin_if_needed();
  const Context& context_;
  VkCommandBuffer commands_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> pools_;
  uint32_t sets_left_ = 0;
  VkQueryPool queries_ = VK_NULL_HANDLE;  // 0: start, 1: end, 2 + i: after dispatch i
  uint32_t query_count_ = 2;
  VkFence fence_ = VK_NULL_HANDLE;
  bool recording_ = false;
  bool finished_ = false;
  bool in_flight_ = false;
  bool time_each_dispatch_ = false;
  const Kernel* bound_ = nullptr;
  size_t dispatches_ = 0;
  size_t barriers_ = 0;
  std::vector<Access> pending_;  // accesses since the last barrier
};

}  // namespace emovae::compute
