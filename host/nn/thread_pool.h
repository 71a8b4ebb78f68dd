#pragma once
// The CPU backend's threads: the caller and `threads - 1` workers share the tasks of one
// parallel loop by claiming them one at a time. The caller starts on the tasks at once and
// waits only for tasks another thread has already begun, so a worker that the OS has not
// scheduled (other programs on the cores) delays nothing: its share is done by whoever runs.
// Idle workers sleep on a condition variable after a short spin instead of spinning (OpenMP's
// default), which would take cores from other programs and, on a loaded machine, from our own
// caller.
// Which thread runs a task never changes its result, so results depend only on how the caller
// cuts the work into tasks.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace emovae::nn {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }
  // Runs task(i) once for every i in [0, count) and returns when all have finished. Not
  // reentrant: one loop at a time, from one caller thread.
  void run(uint32_t count, const std::function<void(uint32_t)>& task);

 private:
  void work();
  // Blocks until `value` differs from `seen`, spinning briefly first; `sleepers` counts the
  // threads asleep on `wake`, so that whoever changes `value` knows whether to notify.
  static uint32_t await_change(const std::atomic<uint32_t>& value, uint32_t seen, std::atomic<int>& sleepers,
                               std::mutex& mutex, std::condition_variable& wake);
  static void publish(std::atomic<int>& sleepers, std::mutex& mutex, std::condition_variable& wake);
  // Claims the next task of the current loop and runs it; false when no task is left.
  bool run_one();

  std::vector<std::thread> workers_;
  std::atomic<uint64_t> claim_{0};     // (task count << 32) | next task index
  std::atomic<uint32_t> loop_{0};      // bumped to start a loop (workers wait on it)
  std::atomic<uint32_t> finished_{0};  // tasks of the current loop that have finished
  std::atomic<int> idle_workers_{0}, caller_asleep_{0};
  std::mutex mutex_;
  std::condition_variable work_ready_, work_done_;
  const std::function<void(uint32_t)>* task_ = nullptr;
  std::atomic<bool> stop_{false};
};

}  // namespace emovae::nn
