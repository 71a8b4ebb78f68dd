// The CPU backend's thread pool: every task of every loop runs exactly once, on loops of any
// size, with more threads than cores, and while other threads keep the cores busy.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "host/nn/thread_pool.h"

namespace emovae {
namespace {

void expect_each_task_once(nn::ThreadPool& pool, int loops, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<uint32_t> size(0, 40);
  for (int loop = 0; loop < loops; ++loop) {
    const uint32_t count = size(rng);
    std::vector<std::atomic<int>> runs(count);
    pool.run(count, [&](uint32_t i) { runs[i].fetch_add(1, std::memory_order_relaxed); });
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(runs[i].load(), 1) << "loop " << loop << " task " << i << " of " << count;
  }
}

TEST(ThreadPoolTest, EveryTaskOfEveryLoopRunsOnce) {
  for (int threads : {1, 2, 3, 8}) {
    nn::ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    expect_each_task_once(pool, 3000, uint32_t(threads));
  }
}

TEST(ThreadPoolTest, LoopsFinishWhileOtherThreadsTakeTheCores) {
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (unsigned i = 0; i < std::max(2u, std::thread::hardware_concurrency()); ++i)
    busy.emplace_back([&] {
      while (!stop.load(std::memory_order_relaxed)) {
      }
    });
  nn::ThreadPool pool(4);
  expect_each_task_once(pool, 300, 7);
  stop = true;
  for (auto& t : busy) t.join();
}

TEST(ThreadPoolTest, TasksSeeTheCallersWritesAndTheCallerSeesTheirs) {
  nn::ThreadPool pool(4);
  std::vector<uint64_t> values(64);
  for (int loop = 1; loop <= 200; ++loop) {
    for (auto& v : values) v = uint64_t(loop);  // written by the caller before the loop
    pool.run(uint32_t(values.size()), [&](uint32_t i) { values[i] = values[i] * 1000 + i; });
    for (uint32_t i = 0; i < values.size(); ++i) ASSERT_EQ(values[i], uint64_t(loop) * 1000 + i);
  }
}

TEST(ThreadPoolTest, NeedsAThread) { EXPECT_THROW(nn::ThreadPool(0), std::invalid_argument); }

}  // namespace
}  // namespace emovae
