#include "host/run/weak_pairs.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace emovae::run {

std::vector<uint32_t> align_clips(const float* a, uint32_t n, const float* b, uint32_t m, uint32_t dims) {
  if (n == 0 || m == 0) throw std::invalid_argument("align_clips: a clip without frames");
  std::vector<uint32_t> path(n);
  if (n == 1 || 2 * (uint64_t(m) - 1) < uint64_t(n) - 1) {
    // Too short to keep the slope above 1/2: stretch uniformly.
    for (uint32_t i = 0; i < n; ++i) path[i] = n == 1 ? 0 : uint32_t(uint64_t(i) * (m - 1) / (n - 1));
    return path;
  }
  const bool subsequence = uint64_t(m) - 1 > 2 * (uint64_t(n) - 1);
  auto distance = [&](uint32_t i, uint32_t j) {
    const float *x = a + size_t(i) * dims, *y = b + size_t(j) * dims;
    double d = 0;
    for (uint32_t k = 0; k < dims; ++k) d += double(x[k] - y[k]) * (x[k] - y[k]);
    return d;
  };
  // cost[(i * m + j) * 2 + z]: the best path to (i, j); z = 1 when its last step was 0.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(size_t(n) * m * 2, inf);
  std::vector<uint8_t> from(size_t(n) * m * 2, 0);  // step (0, 1, 2) and the previous z, as step * 2 + z
  auto at = [&](uint32_t i, uint32_t j, int z) { return (size_t(i) * m + j) * 2 + z; };
  for (uint32_t j = 0; j < (subsequence ? m : 1); ++j) cost[at(0, j, 0)] = distance(0, j);
  for (uint32_t i = 1; i < n; ++i)
    for (uint32_t j = 0; j < m; ++j) {
      double best[2] = {inf, inf};
      uint8_t choice[2] = {0, 0};
      for (uint32_t step = 0; step <= 2 && step <= j; ++step)
        for (int z = 0; z < 2; ++z) {
          if (step == 0 && z == 1) continue;  // no two 0 steps in a row
          const double c = cost[at(i - 1, j - step, z)];
          const int nz = step == 0 ? 1 : 0;
          if (c < best[nz]) {
            best[nz] = c;
            choice[nz] = uint8_t(step * 2 + z);
          }
        }
      if (best[0] == inf && best[1] == inf) continue;
      const double d = distance(i, j);
      for (int z = 0; z < 2; ++z)
        if (best[z] < inf) {
          cost[at(i, j, z)] = best[z] + d;
          from[at(i, j, z)] = choice[z];
        }
    }
  uint32_t j = m - 1;
  int z = cost[at(n - 1, m - 1, 0)] <= cost[at(n - 1, m - 1, 1)] ? 0 : 1;
  if (subsequence) {
    double best = inf;
    for (uint32_t k = 0; k < m; ++k)
      for (int y = 0; y < 2; ++y)
        if (cost[at(n - 1, k, y)] < best) {
          best = cost[at(n - 1, k, y)];
          j = k;
          z = y;
        }
  }
  if (!(cost[at(n - 1, j, z)] < inf)) throw std::logic_error("align_clips: no path (lengths " + std::to_string(n) + ", " + std::to_string(m) + ")");
  for (uint32_t i = n; i-- > 0;) {
    path[i] = j;
    if (i == 0) break;
    const uint8_t c = from[at(i, j, z)];
    j -= c / 2;
    z = c % 2;
  }
  return path;
}

void align_weak_pairs(TrainingData& data, unsigned threads) {
  const auto& names = data.styles;
  data.aligned.assign(names.size(), std::vector<std::vector<uint32_t>>(data.frame_count()));
  struct Pair {
    const Clip *neutral, *take;
    size_t style;
  };
  std::vector<Pair> pairs;  // every (neutral clip, styled clip) of one content, in clip order
  for (const Clip& neutral : data.clips) {
    if (names.empty() || neutral.style != names[0]) continue;
    for (const Clip& take : data.clips) {
      const auto e = std::find(names.begin() + 1, names.end(), take.style) - names.begin();
      if (take.content == neutral.content && e != std::ptrdiff_t(names.size())) pairs.push_back({&neutral, &take, size_t(e)});
    }
  }
  // The alignments are independent: computed in parallel (a whole Bandai-Namco-2 has ~10^5
  // pairs), then filed in pair order, so the targets do not depend on the threads.
  std::vector<std::vector<uint32_t>> paths(pairs.size());
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_lock;
  auto work = [&] {
    try {
      const float* f = data.frames.data();
      for (size_t i = next++; i < pairs.size(); i = next++)
        paths[i] = align_clips(f + size_t(pairs[i].neutral->first) * data.feature_count, pairs[i].neutral->count,
                               f + size_t(pairs[i].take->first) * data.feature_count, pairs[i].take->count, data.feature_count);
    } catch (...) {
      std::lock_guard<std::mutex> hold(failure_lock);
      if (!failure) failure = std::current_exception();
      next = pairs.size();
    }
  };
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<size_t>(threads, pairs.size()); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    for (uint32_t k = 0; k < p.neutral->count; ++k)
      data.aligned[p.style][p.neutral->first + k].push_back(p.take->first + paths[i][k]);
    std::vector<uint32_t>().swap(paths[i]);
  }
}

}  // namespace emovae::run
