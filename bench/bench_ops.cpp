// GEMM throughput of the model's layer shapes, and the fixed costs of submits and dispatches,
// on the Vulkan backend and the CPU backend in one run, the CPU's products by the system's BLAS
// (cpu: nn/blas.h, where one is found) and by Eigen (cpu-eigen) side by side.
//   emovae_bench_ops [--threads=N] [--benchmark_filter=...] [--benchmark_min_time=...]
// --threads: the CPU backend's threads (default: one per core); --threads=1 gives GFLOP/s per core.
// Each timed iteration replays a plan of kRepeat identical ops in one submit, so submit cost is
// spread; each op writes its own output, so nothing orders them (a GPU may overlap them, as in
// a real step independent products). GFLOP/s counts 2*M*N*K per op. Before timing, every
// benchmark checks its product against double precision (within float32's summation bound),
// so a fast wrong kernel reports an error instead of a figure.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>

#include "host/nn/backend.h"
#include "host/nn/cpu_backend.h"

namespace {
using emovae::nn::Activation;
using emovae::nn::Backend;
using emovae::nn::Tensor;

constexpr int kRepeat = 20;
int cpu_threads = 0;  // --threads

Backend& backend(const std::string& kind) {
  static std::map<std::string, std::unique_ptr<Backend>> backends;
  auto& b = backends[kind];
  if (!b) {
    if (kind == "vulkan") b = emovae::nn::make_backend({kind});
    else b = std::make_unique<emovae::nn::CpuBackend>(cpu_threads, kind == "cpu");
    std::fprintf(stderr, "%s: %s\n", kind.c_str(), b->describe().c_str());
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

// The largest error of `got` (rows x cols) against the double-precision product of `product`,
// in units of float32's bound for a sum of k terms (gamma_k times the sum of magnitudes).
double error_in_bounds(Product product, const std::vector<float>& x, const std::vector<float>& w,
                       const std::vector<float>& dy, const std::vector<float>& got, uint32_t batch, uint32_t in,
                       uint32_t out) {
  const double u = 1.0 / (1 << 24);
  double worst = 0;
  const uint32_t rows = product == BackwardParams ? out : batch, cols = product == Forward ? out : in;
  const uint32_t k = product == Forward ? in : product == BackwardInput ? out : batch;
  for (uint32_t i = 0; i < rows; i += std::max(1u, rows / 16))
    for (uint32_t j = 0; j < cols; ++j) {
      double sum = 0, magnitude = 0;
      for (uint32_t r = 0; r < k; ++r) {
        const double term = product == Forward ? double(x[i * in + r]) * w[j * in + r]
                            : product == BackwardInput ? double(dy[i * out + r]) * w[r * in + j]
                                                       : double(dy[r * out + i]) * x[r * in + j];
        sum += term;
        magnitude += std::abs(term);
      }
      if (product == Forward) sum = std::max(sum, 0.0);  // the ReLU epilogue, without a bias (zero)
      if (product == BackwardInput && x[i * in + j] <= 0) sum = 0;  // masked where the ReLU output is 0
      worst = std::max(worst, std::abs(got[i * cols + j] - sum) / ((k + 1) * u * magnitude + 1e-30));
    }
  return worst;
}

void BM_Gemm(benchmark::State& state, std::string kind, Product product, uint32_t batch, uint32_t in, uint32_t out) {
  Backend& b = backend(kind);
  Tensor x = random_tensor(b, batch, in), w = random_tensor(b, out, in), bias = b.alloc(1, out);
  Tensor dy = random_tensor(b, batch, out);
  std::vector<Tensor> results;
  b.begin_plan();
  for (int i = 0; i < kRepeat; ++i) {
    if (product == Forward) b.linear(x, w, bias, results.emplace_back(b.alloc(batch, out)), Activation::Relu);
    if (product == BackwardInput) b.linear_backward_input(dy, w, results.emplace_back(b.alloc(batch, in)), &x);
    if (product == BackwardParams)
      b.linear_backward_params(dy, x, results.emplace_back(b.alloc(out, in)), b.alloc(1, out));
  }
  auto plan = b.end_plan();
  b.run(plan);  // warm-up: first touch of memory, JIT; and the result to check
  const double error = error_in_bounds(product, b.read(x), b.read(w), b.read(dy), b.read(results.back()), batch, in, out);
  if (!(error <= 1.0)) {
    state.SkipWithError(("the product is wrong: an error of " + std::to_string(error) + " times float32's bound").c_str());
    return;
  }
  for (auto _ : state) b.run(plan);
  const double flops = 2.0 * batch * in * out * kRepeat;
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// One submit of an empty plan, and one submit of 200 tiny dispatches: their difference per
// dispatch is the fixed cost of a dispatch inside a command buffer.
void BM_Submit(benchmark::State& state, int dispatches) {
  Backend& b = backend("vulkan");
  Tensor v = b.alloc(1, 4), o = b.alloc(dispatches + 1, 1);  // each dispatch its own output: no barriers
  b.begin_plan();
  for (int i = 0; i < dispatches; ++i) b.segment_sums(v.col_range(0, 1), 1, 1.0f, o.row_range(i, 1));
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
  for (std::string kind : {"vulkan", "cpu", "cpu-eigen"})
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
}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]).rfind("--threads=", 0) == 0) cpu_threads = std::stoi(argv[i] + 10);
    else rest.push_back(argv[i]);
  }
  int count = int(rest.size());
  register_all();
  benchmark::Initialize(&count, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
