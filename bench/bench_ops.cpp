// GEMM throughput of the model's layer shapes, and the fixed costs of submits and dispatches,
// on the Vulkan backend and the Eigen backend in one run.
//   emovae_bench_ops [--benchmark_filter=...] [--benchmark_min_time=...]
// Each timed iteration replays a plan of kRepeat identical ops in one submit, so submit cost is
// spread; GFLOP/s counts 2*M*N*K per op.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <random>

#include "host/nn/backend.h"

namespace {
using emovae::nn::Activation;
using emovae::nn::Backend;
using emovae::nn::Tensor;

constexpr int kRepeat = 20;

Backend& backend(const std::string& kind) {
  static std::map<std::string, std::unique_ptr<Backend>> backends;
  auto& b = backends[kind];
  if (!b) {
    b = emovae::nn::make_backend({kind});
    std::fprintf(stderr, "%s\n", b->describe().c_str());
  }
  return *b;
}

Tensor random_tensor(Backend& b, uint32_t rows, uint32_t cols) {
  Tensor t = b.alloc(rows, cols);
  std::mt19937 rng(rows * 131 + cols);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(t.elements());
  for (auto& x : v) x = u(rng);
  b.write(t, v);
  return t;
}

enum Product { Forward, BackwardInput, BackwardParams };

void BM_Gemm(benchmark::State& state, std::string kind, Product product, uint32_t batch, uint32_t in, uint32_t out) {
  Backend& b = backend(kind);
  Tensor x = random_tensor(b, batch, in), w = random_tensor(b, out, in), bias = random_tensor(b, 1, out);
  Tensor y = random_tensor(b, batch, out), dx = b.alloc(batch, in), dw = b.alloc(out, in), db = b.alloc(1, out);
  b.begin_plan();
  for (int i = 0; i < kRepeat; ++i) {
    if (product == Forward) b.linear(x, w, bias, y, Activation::Relu);
    if (product == BackwardInput) b.linear_backward_input(y, w, dx, &x);
    if (product == BackwardParams) b.linear_backward_params(y, x, dw, db);
  }
  auto plan = b.end_plan();
  b.run(plan);  // warm-up: first touch of memory, JIT
  for (auto _ : state) b.run(plan);
  const double flops = 2.0 * batch * in * out * kRepeat;
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// One submit of an empty plan, and one submit of 200 tiny dispatches: their difference per
// dispatch is the fixed cost of a dispatch inside a command buffer.
void BM_Submit(benchmark::State& state, int dispatches) {
  Backend& b = backend("vulkan");
  Tensor v = b.alloc(1, 4), o = b.alloc(1, 1);
  b.begin_plan();
  for (int i = 0; i < dispatches; ++i) b.segment_sums(v.col_range(0, 1), 1, 1.0f, o);
  auto plan = b.end_plan();
  b.run(plan);
  for (auto _ : state) b.run(plan);
  if (dispatches)
    state.counters["s/dispatch"] =
        benchmark::Counter(dispatches, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

int register_all() {
  const std::pair<uint32_t, uint32_t> layers[] = {{137, 216}, {216, 648}, {648, 216}, {216, 132}};
  const char* names[] = {"forward", "dX=dY.W", "dW=dYT.X"};
  for (std::string kind : {"vulkan", "cpu"})
    for (uint32_t batch : {256u, 1024u})
      for (auto [in, out] : layers)
        for (Product p : {Forward, BackwardInput, BackwardParams}) {
          std::string name = "gemm/" + kind + "/" + names[p] + "/B" + std::to_string(batch) + "/" + std::to_string(in) +
                             "->" + std::to_string(out);
          benchmark::RegisterBenchmark(name.c_str(), BM_Gemm, kind, p, batch, in, out)
              ->Unit(benchmark::kMillisecond)->UseRealTime();
        }
  benchmark::RegisterBenchmark("vulkan/submit_empty", BM_Submit, 0)->Unit(benchmark::kMicrosecond)->UseRealTime();
  benchmark::RegisterBenchmark("vulkan/submit_200_dispatches", BM_Submit, 200)->Unit(benchmark::kMicrosecond)->UseRealTime();
  return 0;
}
const int registered = register_all();
}  // namespace

BENCHMARK_MAIN();
