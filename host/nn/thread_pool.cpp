#include "host/nn/thread_pool.h"

#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define EMOVAE_PAUSE() _mm_pause()
#else
#define EMOVAE_PAUSE() std::this_thread::yield()
#endif

namespace emovae::nn {
namespace {
// About 20-50 microseconds of pauses: the gap between two ops of a plan on an idle machine, so
// that workers are awake for the next op; past it they sleep and cost other programs nothing.
constexpr int kSpins = 4096;

uint64_t claim_word(uint32_t count, uint32_t next) { return uint64_t(count) << 32 | next; }
}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("a thread pool needs at least one thread");
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_seq_cst);
  loop_.fetch_add(1, std::memory_order_seq_cst);
  publish(idle_workers_, mutex_, work_ready_);
  for (auto& w : workers_) w.join();
}

// The change to the watched value is made (seq_cst) before `sleepers` is read, and a sleeper
// counts itself (seq_cst) before it reads the value under the mutex: either the changer sees
// the sleeper and notifies under the mutex, or the sleeper sees the change and does not sleep.
uint32_t ThreadPool::await_change(const std::atomic<uint32_t>& value, uint32_t seen, std::atomic<int>& sleepers,
                                  std::mutex& mutex, std::condition_variable& wake) {
  uint32_t now = value.load(std::memory_order_acquire);
  for (int i = 0; now == seen && i < kSpins; ++i) {
    EMOVAE_PAUSE();
    now = value.load(std::memory_order_acquire);
  }
  if (now != seen) return now;
  sleepers.fetch_add(1, std::memory_order_seq_cst);
  {
    std::unique_lock lock(mutex);
    wake.wait(lock, [&] { return (now = value.load(std::memory_order_seq_cst)) != seen; });
  }
  sleepers.fetch_sub(1, std::memory_order_relaxed);
  return now;
}

void ThreadPool::publish(std::atomic<int>& sleepers, std::mutex& mutex, std::condition_variable& wake) {
  if (sleepers.load(std::memory_order_seq_cst) == 0) return;
  { std::lock_guard lock(mutex); }  // a sleeper between its check and its wait holds the mutex
  wake.notify_all();
}

// The claim word holds (task count, next index). A claim succeeds only while index < count,
// i.e. while the loop it belongs to still has unclaimed tasks; task_ is written before the
// word that opens a loop (release) and rewritten only after every claimed task has finished,
// so whoever wins a claim reads the task of that loop.
bool ThreadPool::run_one() {
  uint64_t c = claim_.load(std::memory_order_acquire);
  for (;;) {
    const uint32_t count = uint32_t(c >> 32), next = uint32_t(c);
    if (next >= count) return false;
    if (claim_.compare_exchange_weak(c, c + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
      (*task_)(next);
      if (finished_.fetch_add(1, std::memory_order_seq_cst) + 1 == count) publish(caller_asleep_, mutex_, work_done_);
      return true;
    }
  }
}

void ThreadPool::work() {
  uint32_t seen = 0;  // the loop count when the pool was made: a worker that starts late still sees every bump
  for (;;) {
    seen = await_change(loop_, seen, idle_workers_, mutex_, work_ready_);
    if (stop_.load(std::memory_order_acquire)) return;
    while (run_one()) {
    }
  }
}

void ThreadPool::run(uint32_t count, const std::function<void(uint32_t)>& task) {
  if (count == 0) return;
  if (workers_.empty() || count == 1) {
    for (uint32_t i = 0; i < count; ++i) task(i);
    return;
  }
  task_ = &task;
  finished_.store(0, std::memory_order_relaxed);
  claim_.store(claim_word(count, 0), std::memory_order_release);
  loop_.fetch_add(1, std::memory_order_seq_cst);
  publish(idle_workers_, mutex_, work_ready_);
  while (run_one()) {
  }
  // Only tasks that another thread has begun are left: wait for them.
  for (uint32_t done = finished_.load(std::memory_order_acquire); done != count;)
    done = await_change(finished_, done, caller_asleep_, mutex_, work_done_);
}

}  // namespace emovae::nn
