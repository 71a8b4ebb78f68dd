// Every kernel on the Vulkan backend (lavapipe in CI) against the Eigen reference, over shapes
// that are not multiples of the tile sizes, batch size 1 and grouped (batched) products.
//
// Tolerances. A float32 dot product of length K, summed in any order, is within
// gamma_K * sum_k |a_k b_k| of the exact value, gamma_K = K u / (1 - K u), u = 2^-24 (Higham,
// Accuracy and Stability of Numerical Algorithms, 3.1). Both backends obey that bound, so their
// difference is within twice it; the bias adds one more rounding (K + 1 terms). Exact products
// are computed in double here and each backend is checked against them. A tanh epilogue adds the
// function's own error on each side: GLSL leaves tanh's precision to the implementation; we allow
// 8 ulp of 1.0 (4.8e-7), which lavapipe's and glibc's tanh meet.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include "support/backends.h"

namespace emovae {
namespace {
using nn::Activation;
using nn::Tensor;
using testing::cpu;
using testing::tensor_with;
using testing::uniform_values;
using testing::vulkan;

constexpr double kUnit = 1.0 / (1 << 24);
double gamma(double n) { return n * kUnit / (1 - n * kUnit); }

class OpsTest : public ::testing::Test {
 protected:
  void TearDown() override { testing::expect_no_validation_messages(); }
};

// The GEMMs run on the CPU with the system's BLAS (where one is found) and with Eigen, and on
// Vulkan with each of its two kernels.
std::vector<nn::Backend*> gemm_backends() {
  return {&cpu(), &testing::cpu_eigen(), &vulkan(), &testing::vulkan_shared_tiles()};
}

struct GemmShape {
  uint32_t groups, m, n, k;
};

std::string name(const GemmShape& s) {
  return std::to_string(s.groups) + "x(" + std::to_string(s.m) + "x" + std::to_string(s.n) + "x" +
         std::to_string(s.k) + ")";
}

const GemmShape kShapes[] = {{1, 1, 1, 1},      {1, 7, 133, 5},  {1, 7, 5, 133},   {1, 1000, 137, 216},
                             {2, 256, 216, 137}, {1, 33, 648, 216}, {2, 3, 6, 216}, {1, 17, 8, 19},
                             {3, 65, 132, 216},  {1, 1, 216, 648}};

// Compares a backend's result with the exact value and the bound above, element by element.
void expect_within(const std::vector<float>& got, const std::vector<double>& exact, const std::vector<double>& bound,
                   const std::string& what) {
  ASSERT_EQ(got.size(), exact.size()) << what;
  int reported = 0;
  for (size_t i = 0; i < got.size(); ++i)
    if (!(std::abs(got[i] - exact[i]) <= bound[i]) && reported++ < 5)
      ADD_FAILURE() << what << ": element " << i << " is " << got[i] << ", exact " << exact[i] << ", allowed error "
                    << bound[i];
}

// Exact X W^T + b, act, and its error bound, in double.
void exact_linear(const GemmShape& s, const std::vector<float>& x, const std::vector<float>& w,
                  const std::vector<float>& b, Activation act, std::vector<double>& exact, std::vector<double>& bound) {
  exact.assign(size_t(s.groups) * s.m * s.n, 0);
  bound.assign(exact.size(), 0);
  for (uint32_t g = 0; g < s.groups; ++g)
    for (uint32_t i = 0; i < s.m; ++i)
      for (uint32_t j = 0; j < s.n; ++j) {
        double sum = b[g * s.n + j], mag = std::abs(b[g * s.n + j]);
        for (uint32_t r = 0; r < s.k; ++r) {
          double p = double(x[(size_t(g) * s.m + i) * s.k + r]) * w[(size_t(g) * s.n + j) * s.k + r];
          sum += p;
          mag += std::abs(p);
        }
        size_t o = (size_t(g) * s.m + i) * s.n + j;
        double err = gamma(s.k + 1) * mag;
        if (act == Activation::Relu) sum = std::max(sum, 0.0);
        if (act == Activation::LeakyRelu && sum < 0) {
          // err stays: a computed sum on the other side of the kink is off by at most err, and
          // the slope's product adds one rounding.
          sum *= nn::kLeakyReluSlope;
          err += kUnit * std::abs(sum);
        }
        if (act == Activation::Tanh) {
          sum = std::tanh(sum);
          err += 8 * std::ldexp(1.0, -24);  // tanh's own error (see the top of this file); |tanh'| <= 1
        }
        exact[o] = sum;
        bound[o] = err;
      }
}

TEST_F(OpsTest, LinearForwardMatchesExactProductsOnBothBackends) {
  for (const GemmShape& s : kShapes)
    for (Activation act : {Activation::None, Activation::Relu, Activation::Tanh, Activation::LeakyRelu}) {
      auto x = uniform_values(size_t(s.groups) * s.m * s.k, -1, 1, s.m + 7 * s.k);
      auto w = uniform_values(size_t(s.groups) * s.n * s.k, -1, 1, s.n + 3 * s.k);
      auto b = uniform_values(size_t(s.groups) * s.n, -1, 1, s.n);
      std::vector<double> exact, bound;
      exact_linear(s, x, w, b, act, exact, bound);
      for (nn::Backend* backend : gemm_backends()) {
        Tensor tx = tensor_with(*backend, s.groups, s.m, s.k, x), tw = tensor_with(*backend, s.groups, s.n, s.k, w);
        Tensor tb = tensor_with(*backend, s.groups, 1, s.n, b), ty = backend->alloc(s.groups, s.m, s.n);
        backend->begin_plan();
        backend->linear(tx, tw, tb, ty, act);
        backend->run(backend->end_plan());
        expect_within(backend->read(ty), exact, bound,
                      backend->describe() + " linear " + name(s) + " act " + std::to_string(int(act)));
      }
    }
}

TEST_F(OpsTest, LinearBackwardProductsMatchExactProducts) {
  for (const GemmShape& s : kShapes) {
    // y = x w^T with x [m, k], w [n, k]; dy [m, n].
    auto x = uniform_values(size_t(s.groups) * s.m * s.k, -1, 1, 11 + s.m);
    auto w = uniform_values(size_t(s.groups) * s.n * s.k, -1, 1, 13 + s.n);
    auto dy = uniform_values(size_t(s.groups) * s.m * s.n, -1, 1, 17 + s.k);
    // An activation's output: where it is <= 0 (a third of the elements) the ReLU zeroes the
    // gradient and the leaky ReLU scales it by its slope.
    auto mask = uniform_values(size_t(s.groups) * s.m * s.k, -1, 2, 19);
    std::vector<double> dx(x.size()), dx_bound(x.size()), dw(w.size()), dw_bound(w.size()), db(size_t(s.groups) * s.n),
        db_bound(db.size());
    for (uint32_t g = 0; g < s.groups; ++g) {
      for (uint32_t i = 0; i < s.m; ++i)
        for (uint32_t r = 0; r < s.k; ++r) {
          double sum = 0, mag = 0;
          for (uint32_t j = 0; j < s.n; ++j) {
            double p = double(dy[(size_t(g) * s.m + i) * s.n + j]) * w[(size_t(g) * s.n + j) * s.k + r];
            sum += p;
            mag += std::abs(p);
          }
          size_t o = (size_t(g) * s.m + i) * s.k + r;
          dx[o] = sum;  // before the mask, applied below
          dx_bound[o] = gamma(s.n) * mag;
        }
      for (uint32_t j = 0; j < s.n; ++j) {
        double bsum = 0, bmag = 0;
        for (uint32_t i = 0; i < s.m; ++i) {
          bsum += dy[(size_t(g) * s.m + i) * s.n + j];
          bmag += std::abs(dy[(size_t(g) * s.m + i) * s.n + j]);
        }
        db[g * s.n + j] = bsum;
        db_bound[g * s.n + j] = gamma(s.m) * bmag;
        for (uint32_t r = 0; r < s.k; ++r) {
          double sum = 0, mag = 0;
          for (uint32_t i = 0; i < s.m; ++i) {
            double p = double(dy[(size_t(g) * s.m + i) * s.n + j]) * x[(size_t(g) * s.m + i) * s.k + r];
            sum += p;
            mag += std::abs(p);
          }
          dw[(size_t(g) * s.n + j) * s.k + r] = sum;
          dw_bound[(size_t(g) * s.n + j) * s.k + r] = gamma(s.m) * mag;
        }
      }
    }
    // The masked gradients: zero (ReLU), or the slope's product with one more rounding (leaky).
    std::vector<double> dx_relu(dx), dx_leaky(dx), dx_leaky_bound(dx_bound);
    for (size_t o = 0; o < dx.size(); ++o)
      if (!(mask[o] > 0)) {
        dx_relu[o] = 0;
        dx_leaky[o] = nn::kLeakyReluSlope * dx[o];
        dx_leaky_bound[o] = nn::kLeakyReluSlope * dx_bound[o] + kUnit * std::abs(dx_leaky[o]);
      }
    for (nn::Backend* backend : gemm_backends()) {
      Tensor tx = tensor_with(*backend, s.groups, s.m, s.k, x), tw = tensor_with(*backend, s.groups, s.n, s.k, w);
      Tensor tdy = tensor_with(*backend, s.groups, s.m, s.n, dy), tmask = tensor_with(*backend, s.groups, s.m, s.k, mask);
      Tensor tdx = backend->alloc(s.groups, s.m, s.k), tdx_leaky = backend->alloc(s.groups, s.m, s.k);
      Tensor tdw = backend->alloc(s.groups, s.n, s.k), tdb = backend->alloc(s.groups, 1, s.n);
      backend->begin_plan();
      backend->linear_backward_input(tdy, tw, tdx, &tmask);
      backend->linear_backward_input(tdy, tw, tdx_leaky, &tmask, Activation::LeakyRelu);
      backend->linear_backward_params(tdy, tx, tdw, tdb);
      backend->run(backend->end_plan());
      std::string who = backend->describe() + " " + name(s);
      expect_within(backend->read(tdx), dx_relu, dx_bound, who + " dX");
      expect_within(backend->read(tdx_leaky), dx_leaky, dx_leaky_bound, who + " dX through a leaky ReLU");
      expect_within(backend->read(tdw), dw, dw_bound, who + " dW");
      expect_within(backend->read(tdb), db, db_bound, who + " db");
    }
  }
}

// The CPU's products are the same from run to run and from one backend to another of the same
// thread count, with the system's BLAS as with Eigen: each block of rows goes to one call.
TEST_F(OpsTest, CpuProductsAreTheSameFromRunToRun) {
  const GemmShape s{2, 1000, 216, 137};
  auto x = uniform_values(size_t(s.groups) * s.m * s.k, -1, 1, 3), w = uniform_values(size_t(s.groups) * s.n * s.k, -1, 1, 4);
  auto dy = uniform_values(size_t(s.groups) * s.m * s.n, -1, 1, 5);
  auto run = [&](nn::Backend& backend) {
    Tensor tx = tensor_with(backend, s.groups, s.m, s.k, x), tw = tensor_with(backend, s.groups, s.n, s.k, w);
    Tensor tb = backend.alloc(s.groups, 1, s.n), ty = backend.alloc(s.groups, s.m, s.n);
    Tensor tdy = tensor_with(backend, s.groups, s.m, s.n, dy), tdx = backend.alloc(s.groups, s.m, s.k);
    Tensor tdw = backend.alloc(s.groups, s.n, s.k), tdb = backend.alloc(s.groups, 1, s.n);
    backend.begin_plan();
    backend.linear(tx, tw, tb, ty, Activation::Relu);
    backend.linear_backward_input(tdy, tw, tdx, &tx);
    backend.linear_backward_params(tdy, tx, tdw, tdb);
    backend.run(backend.end_plan());
    std::vector<float> out = backend.read(ty), dx = backend.read(tdx), dw = backend.read(tdw);
    out.insert(out.end(), dx.begin(), dx.end());
    out.insert(out.end(), dw.begin(), dw.end());
    return out;
  };
  for (bool blas : {true, false}) {
    nn::CpuBackend first(2, blas), second(2, blas);
    const auto a = run(first);
    EXPECT_EQ(run(first), a) << first.describe();
    EXPECT_EQ(run(second), a) << second.describe();
  }
}

// A row's product does not depend on how many rows it is computed with, nor on where in its
// tensor it is (a clip alone and in a batch plan, a block of any thread count): OpenBLAS takes
// other kernels for small calls, which the backend keeps out of reach (CpuBackend::product),
// Eigen sums a last partial panel of rows otherwise, and its element-wise passes peel elements
// until an address is aligned. Every layer shape of the models, forward (with the tanh
// epilogue) and backward to the input (with the ReLU mask), on both of the CPU's product
// paths and thread counts, rows alone, from row 0 and from row 5, against the same rows
// inside 1000: the same bits.
TEST_F(OpsTest, CpuRowsDoNotDependOnTheRowsBesideThem) {
  const std::pair<uint32_t, uint32_t> layers[] = {{216, 137}, {648, 216}, {216, 648}, {132, 216}, {6, 216}, {216, 8},
                                                   {216, 132}, {216, 1320}};  // (outputs, inputs)
  const uint32_t all = 1000;
  for (bool blas : {true, false})
    for (int threads : {1, 2}) {
      nn::CpuBackend backend(threads, blas);
      for (auto [n, k] : layers) {
        const auto x = uniform_values(size_t(all) * k, -1, 1, n), w = uniform_values(size_t(n) * k, -1, 1, k);
        const auto dy = uniform_values(size_t(all) * n, -1, 1, n + k), bias = uniform_values(n, -1, 1, n * k);
        auto run = [&](uint32_t first, uint32_t rows) {
          auto rows_of = [&](const std::vector<float>& v, uint32_t cols) {
            return std::vector<float>(v.begin() + size_t(first) * cols, v.begin() + size_t(first + rows) * cols);
          };
          Tensor tx = tensor_with(backend, 1, rows, k, rows_of(x, k)), tdy = tensor_with(backend, 1, rows, n, rows_of(dy, n));
          Tensor tw = tensor_with(backend, 1, n, k, w), tb = tensor_with(backend, 1, 1, n, bias);
          Tensor ty = backend.alloc(1, rows, n), tdx = backend.alloc(1, rows, k);
          backend.begin_plan();
          backend.linear(tx, tw, tb, ty, Activation::Tanh);
          backend.linear_backward_input(tdy, tw, tdx, &tx);  // x's signs as the ReLU's mask
          const nn::PlanId plan = backend.end_plan();
          backend.run(plan);
          backend.free(plan);
          auto result = std::pair{backend.read(ty), backend.read(tdx)};
          for (const Tensor& t : {tx, tdy, tw, tb, ty, tdx}) backend.free(t);
          return result;
        };
        const auto [y_all, dx_all] = run(0, all);
        for (uint32_t first : {0u, 5u})
          for (uint32_t rows : {1u, 2u, 3u, 7u, 8u, 15u, 16u, 17u, 35u, 36u, 79u, 80u, 81u, 100u, 127u, 128u, 129u, 255u,
                                300u, 384u, 771u, 990u}) {
            const auto [y, dx] = run(first, rows);
            const std::string what = backend.describe() + ", layer " + std::to_string(k) + " -> " + std::to_string(n) +
                                     ", rows " + std::to_string(first) + " to " + std::to_string(first + rows - 1);
            EXPECT_TRUE(std::equal(y.begin(), y.end(), y_all.begin() + size_t(first) * n)) << what << ": forward";
            EXPECT_TRUE(std::equal(dx.begin(), dx.end(), dx_all.begin() + size_t(first) * k)) << what << ": backward to the input";
          }
      }
    }
}

// On GPUs (shared tiles) a weight gradient with few output blocks and a long reduction is cut
// into slices added by a second pass (its results are checked with the other shapes above,
// {1, 1000, 137, 216} among them); lavapipe's register blocks take it in one.
TEST_F(OpsTest, LongWeightGradientsAreSplitOnGpus) {
  for (nn::Backend* backend : {static_cast<nn::Backend*>(&vulkan()), static_cast<nn::Backend*>(&testing::vulkan_shared_tiles())}) {
    Tensor dy = backend->alloc(1000, 137), x = backend->alloc(1000, 216), dw = backend->alloc(137, 216), db = backend->alloc(1, 137);
    backend->begin_plan();
    backend->linear_backward_params(dy, x, dw, db);
    const nn::PlanId plan = backend->end_plan();
    EXPECT_EQ(backend->stats(plan).dispatches, backend == &vulkan() ? 1u : 2u) << backend->describe();
    backend->free(plan);
  }
}

// Elementwise ops: both backends compute the same float expressions in the same order, so
// they differ only where the GPU's exp/sqrt/division round differently from glibc's
// (GLSL allows 3 ulp for exp, 2.5 ulp for division, sqrt as inverse sqrt: 2 ulp), and what
// follows from that through a few operations. We allow 1e-5 relative (~84 ulp) plus 1e-6
// absolute for values near zero.
void expect_close(const std::vector<float>& a, const std::vector<float>& b, const std::string& what,
                  float rel = 1e-5f, float abs = 1e-6f) {
  ASSERT_EQ(a.size(), b.size()) << what;
  int reported = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (!(std::abs(a[i] - b[i]) <= abs + rel * std::abs(b[i])) && reported++ < 5)
      ADD_FAILURE() << what << ": element " << i << ": vulkan " << a[i] << ", cpu " << b[i];
}

// Runs `record` on both backends with the same inputs and compares the outputs.
template <class Record>
void compare_backends(const std::vector<std::tuple<uint32_t, uint32_t, std::vector<float>>>& inputs,
                      const std::vector<std::pair<uint32_t, uint32_t>>& outputs, Record record, const std::string& what,
                      float rel = 1e-5f, float abs = 1e-6f) {
  std::vector<std::vector<float>> results[2];
  nn::Backend* backends[2] = {&vulkan(), &cpu()};
  for (int k = 0; k < 2; ++k) {
    std::vector<Tensor> in, out;
    for (const auto& [rows, cols, values] : inputs) in.push_back(tensor_with(*backends[k], 1, rows, cols, values));
    for (const auto& [rows, cols] : outputs) {
      out.push_back(backends[k]->alloc(rows, cols));
      backends[k]->write(out.back(), uniform_values(size_t(rows) * cols, -1, 1, rows + cols));  // accumulators
    }
    backends[k]->begin_plan();
    record(*backends[k], in, out);
    backends[k]->run(backends[k]->end_plan());
    for (const Tensor& t : out) results[k].push_back(backends[k]->read(t));
  }
  for (size_t i = 0; i < outputs.size(); ++i)
    expect_close(results[0][i], results[1][i], what + " output " + std::to_string(i), rel, abs);
}

Tensor control_tensor(nn::Backend& b, uint64_t seed, uint64_t step) {
  Tensor c = b.alloc(1, nn::kControlFloats);
  b.write_control(c, {seed, step, 1e-3f, 0.1f, 0.001f});
  return c;
}

TEST_F(OpsTest, ReparameterizeAndItsBackwardMatch) {
  for (uint32_t rows : {1u, 5u, 300u}) {
    auto stats = uniform_values(rows * 6, -2, 2, rows);
    auto dz = uniform_values(rows * 3, -1, 1, rows + 1);
    compare_backends({{rows, 6, stats}, {rows, 3, dz}}, {{rows, 3}, {rows, 3}, {rows, 1}, {rows, 6}},
                     [](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       Tensor control = control_tensor(b, 42, 7);
                       b.reparameterize(in[0], control, 3, out[0], out[1], out[2]);
                       b.reparameterize_backward(in[0], out[0], in[1], 0.001f / 256, out[3]);
                     },
                     "reparameterize rows " + std::to_string(rows));
  }
}

TEST_F(OpsTest, AdainAndItsBackwardMatch) {
  for (auto [xr, yr] : {std::pair{1u, 1u}, {2u, 7u}, {256u, 256u}, {90u, 311u}, {5000u, 64u}}) {
    auto x = uniform_values(xr * 3, -2, 2, xr), y = uniform_values(yr * 3, -1, 3, yr);
    auto g = uniform_values(xr * 3, -1, 1, xr + yr);
    compare_backends({{xr, 3, x}, {yr, 3, y}, {xr, 3, g}}, {{xr, 3}, {xr, 3}, {yr, 3}},
                     [](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       b.adain(in[0], in[1], 0.3f, 1e-5f, out[0]);
                       b.adain_backward(in[0], in[1], 0.3f, 1e-5f, in[2], out[1], out[2]);
                     },
                     "adain " + std::to_string(xr) + "x" + std::to_string(yr));
  }
}

TEST_F(OpsTest, AdainAlphaZeroIsIdentityAndAlphaOneTakesTheStyleStatistics) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    auto x = uniform_values(200 * 3, -2, 2, 1), y = uniform_values(150 * 3, 1, 5, 2);
    Tensor tx = tensor_with(*b, 1, 200, 3, x), ty = tensor_with(*b, 1, 150, 3, y);
    Tensor out0 = b->alloc(200, 3), out1 = b->alloc(200, 3);
    b->begin_plan();
    b->adain(tx, ty, 0.0f, 1e-5f, out0);
    b->adain(tx, ty, 1.0f, 1e-5f, out1);
    b->run(b->end_plan());
    EXPECT_EQ(b->read(out0), x) << b->describe();
    auto o = b->read(out1);
    for (int c = 0; c < 3; ++c) {
      double mo = 0, my = 0, mx = 0, vo = 0, vy = 0, vx = 0;
      for (int r = 0; r < 200; ++r) mo += o[r * 3 + c] / 200.0, mx += x[r * 3 + c] / 200.0;
      for (int r = 0; r < 150; ++r) my += y[r * 3 + c] / 150.0;
      for (int r = 0; r < 200; ++r) vo += (o[r * 3 + c] - mo) * (o[r * 3 + c] - mo) / 200.0;
      for (int r = 0; r < 200; ++r) vx += (x[r * 3 + c] - mx) * (x[r * 3 + c] - mx) / 200.0;
      for (int r = 0; r < 150; ++r) vy += (y[r * 3 + c] - my) * (y[r * 3 + c] - my) / 150.0;
      // Float rounding of values of magnitude ~5: 1e-5 absolute is ~20 ulp.
      EXPECT_NEAR(mo, my, 1e-5) << b->describe() << " column " << c;
      // sigma = sqrt(var + eps) on both sides, so std(out) = sigma_y * std(x) / sigma_x.
      EXPECT_NEAR(std::sqrt(vo), std::sqrt(vy + 1e-5) * std::sqrt(vx / (vx + 1e-5)), 1e-5) << b->describe();
    }
  }
}

// The reductions (MSE rows, segment sums, AdaIN's statistics) add in one fixed tree on both
// backends, so they differ only where the GPU fuses a multiply into an add the CPU rounds
// twice, or the other way round: at most one rounding of each product, which is within
// gamma(terms per lane + tree depth) of the sum of the terms' magnitudes. The MSE's terms are
// squares (all positive): 1e-5 relative covers lanes of up to ~80 terms (1188 columns, 5000
// rows) with room.
TEST_F(OpsTest, MseSegmentSumsOnehotAndAdamMatch) {
  for (uint32_t cols : {132u, 1188u}) {
    auto y = uniform_values(30 * cols, -0.99f, 0.99f, 1), t = uniform_values(10 * cols, -1, 1, 2);
    auto w = uniform_values(30, 0, 2, 3);
    compare_backends({{30, cols, y}, {10, cols, t}, {30, 1, w}}, {{30, cols}, {30, 1}, {3, 1}, {30, cols}, {30, 1}},
                     [&](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       b.mse(in[0], in[1], nullptr, 1.0f / (10 * cols), true, out[0], out[1]);
                       b.segment_sums(out[1], 10, 1.0f / (10 * cols), out[2]);
                       b.mse(in[0], in[1], &in[2], 0.5f, false, out[3], out[4]);
                     },
                     "mse " + std::to_string(cols) + " columns");
  }
  for (uint32_t segment : {1u, 63u, 64u, 300u, 5000u}) {
    auto v = uniform_values(2 * segment, -1, 1, segment);
    compare_backends({{2 * segment, 1, v}}, {{2, 1}},
                     [&](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       b.segment_sums(in[0], segment, 0.5f, out[0]);
                     },
                     "segment_sums " + std::to_string(segment), 1e-5f, 1e-5f);
  }
  // add_scaled: scales that are powers of two make the product exact, so both backends must
  // agree bit for bit; the second call adds into its first operand in place.
  auto a = uniform_values(7 * 9, -1, 1, 4), b = uniform_values(7 * 9, -1, 1, 5);
  compare_backends({{7, 9, a}, {7, 9, b}}, {{7, 9}, {7, 9}},
                   [](nn::Backend& be, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                     be.add_scaled(in[0], in[1], -1.0f, out[0]);
                     be.add_scaled(in[0], in[1], 0.5f, out[1]);
                     be.add_scaled(out[1], in[0], 1.0f, out[1]);
                   },
                   "add_scaled", 0, 0);
  for (float scale : {-1.0f, 0.5f}) {  // against the definition, in place included
    auto& cpu_backend = cpu();
    Tensor ta = tensor_with(cpu_backend, 1, 7, 9, a), tb = tensor_with(cpu_backend, 1, 7, 9, b);
    cpu_backend.begin_plan();
    cpu_backend.add_scaled(ta, tb, scale, ta);
    cpu_backend.run(cpu_backend.end_plan());
    auto got = cpu_backend.read(ta);
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(got[i], a[i] + scale * b[i]) << "add_scaled element " << i;
  }
  std::vector<float> labels = {0, 4, 2, 2, 1, 3, 0};
  compare_backends({{7, 1, labels}}, {{7, 5}},
                   [](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) { b.onehot(in[0], out[0]); },
                   "onehot", 0, 0);
  for (uint32_t count : {1u, 7u, 1000u, 4097u}) {
    auto p = uniform_values(count, -1, 1, count), g = uniform_values(count, -1, 1, count + 1);
    auto m = uniform_values(count, -0.1f, 0.1f, count + 2), v = uniform_values(count, 0, 0.01f, count + 3);
    compare_backends({{1, count, g}}, {{1, count}, {1, count}, {1, count}},
                     [&](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       b.write(out[0], p);
                       b.write(out[1], m);
                       b.write(out[2], v);
                       b.adam(out[0], in[0], out[1], out[2], control_tensor(b, 1, 1), {});
                     },
                     "adam " + std::to_string(count));
  }
}

TEST_F(OpsTest, OnehotWritesBesideFeaturesWithoutTouchingThem) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    auto features = uniform_values(4 * 8, -1, 1, 5);
    const std::vector<float> label_values = {1, 0, 4, 2};
    Tensor d = tensor_with(*b, 1, 4, 8, features), labels = tensor_with(*b, 1, 4, 1, label_values);
    b->begin_plan();
    b->onehot(labels, d.col_range(3, 5));
    b->run(b->end_plan());
    auto out = b->read(d);
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(out[r * 8 + c], features[r * 8 + c]);
      for (int c = 0; c < 5; ++c) EXPECT_EQ(out[r * 8 + 3 + c], float(c) == label_values[r] ? 1.0f : 0.0f);
    }
  }
}

// The ops over time (backend.h) against plain loops in double, on both backends. The copies
// (time_windows, repeat_rows by 1) are exact; a sum of n floats in any order is within
// gamma_n sum |terms| (top of this file), one product or quotient within u of its result.
struct TimeShape {
  uint32_t clips, frames, cols;
  nn::TimeWindow window;
};
const TimeShape kTimeShapes[] = {
    {3, 64, 126, {5, 1, 2}},  // the pilot's layers: a frame's neighbourhood,
    {2, 64, 128, {4, 2, 1}},  // time halved,
    {2, 7, 3, {5, 2, 2}},     // a clip of odd length,
    {1, 16, 5, {3, 1, 1}},    // the decoder's,
    {1, 1, 6, {3, 1, 1}},     // one frame,
    {2, 9, 130, {2, 3, 0}},   // a stride past the window (frames no window holds), columns not a multiple of 4
    {1, 5, 3, {7, 1, 3}},     // a window longer than the clip
};

std::string name(const TimeShape& s) {
  return std::to_string(s.clips) + " clips of " + std::to_string(s.frames) + "x" + std::to_string(s.cols) +
         ", window " + std::to_string(s.window.size) + "/" + std::to_string(s.window.stride) + "/" +
         std::to_string(s.window.padding);
}

template <class Record>
std::vector<float> run_time_op(nn::Backend& b, const std::vector<std::tuple<uint32_t, uint32_t, std::vector<float>>>& inputs,
                               uint32_t out_rows, uint32_t out_cols, Record record) {
  std::vector<Tensor> in;
  for (const auto& [rows, cols, values] : inputs) in.push_back(tensor_with(b, 1, rows, cols, values));
  Tensor out = b.alloc(out_rows, out_cols);
  b.write(out, uniform_values(size_t(out_rows) * out_cols, -1, 1, 99));  // nothing of it may stay
  b.begin_plan();
  record(b, in, out);
  b.run(b.end_plan());
  return b.read(out);
}

TEST_F(OpsTest, TimeWindowsAndTheirBackwardMatchPlainLoops) {
  for (const TimeShape& s : kTimeShapes) {
    const uint32_t steps = s.window.steps(s.frames), rows = s.clips * s.frames, width = s.window.size * s.cols;
    ASSERT_GT(steps, 0u) << name(s);
    auto x = uniform_values(size_t(rows) * s.cols, -1, 1, rows + s.cols);
    auto g = uniform_values(size_t(s.clips) * steps * width, -1, 1, steps + width);
    std::vector<double> windows(size_t(s.clips) * steps * width), zero(windows.size());
    std::vector<double> dx(x.size()), dx_bound(x.size());
    for (uint32_t k = 0; k < s.clips; ++k)
      for (uint32_t o = 0; o < steps; ++o)
        for (uint32_t j = 0; j < s.window.size; ++j) {
          const int64_t t = int64_t(o) * s.window.stride + j - s.window.padding;
          if (t < 0 || t >= s.frames) continue;
          for (uint32_t c = 0; c < s.cols; ++c) {
            const size_t w = (size_t(k) * steps + o) * width + j * s.cols + c, f = (size_t(k) * s.frames + t) * s.cols + c;
            windows[w] = x[f];
            dx[f] += g[w];
            dx_bound[f] += std::abs(g[w]);
          }
        }
    for (auto& b : dx_bound) b *= gamma(s.window.size);
    for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
      const std::string who = b->describe() + " " + name(s);
      auto got = run_time_op(*b, {{rows, s.cols, x}}, s.clips * steps, width, [&](nn::Backend& be, auto& in, Tensor& out) {
        be.time_windows(in[0], s.frames, s.window, out);
      });
      expect_within(got, windows, zero, who + " time_windows");
      got = run_time_op(*b, {{s.clips * steps, width, g}}, rows, s.cols, [&](nn::Backend& be, auto& in, Tensor& out) {
        be.time_windows_backward(in[0], s.frames, s.window, out);
      });
      expect_within(got, dx, dx_bound, who + " time_windows_backward");
    }
  }
}

TEST_F(OpsTest, RepeatAndSumRowsMatchPlainLoops) {
  for (const TimeShape& s : kTimeShapes) {
    const uint32_t rows = s.clips * s.frames;
    auto x = uniform_values(size_t(rows) * s.cols, -1, 1, rows + 3 * s.cols);
    // Upsampling by 2, and a clip's mean over time spread back over its frames.
    for (auto [count, scale] : {std::pair{2u, 1.0f}, {s.frames, 1.0f / float(s.frames)}}) {
      std::vector<double> repeated(size_t(rows) * count * s.cols), repeated_bound(repeated.size());
      for (size_t r = 0; r < size_t(rows) * count; ++r)
        for (uint32_t c = 0; c < s.cols; ++c) {
          repeated[r * s.cols + c] = double(scale) * x[(r / count) * s.cols + c];
          repeated_bound[r * s.cols + c] = kUnit * std::abs(repeated[r * s.cols + c]);
        }
      std::vector<double> sums(size_t(rows / count) * s.cols), sums_bound(sums.size());
      if (rows % count == 0)
        for (uint32_t r = 0; r < rows / count; ++r)
          for (uint32_t c = 0; c < s.cols; ++c) {
            double sum = 0, mag = 0;
            for (uint32_t i = 0; i < count; ++i) {
              sum += x[(size_t(r) * count + i) * s.cols + c];
              mag += std::abs(x[(size_t(r) * count + i) * s.cols + c]);
            }
            sums[size_t(r) * s.cols + c] = double(scale) * sum;
            sums_bound[size_t(r) * s.cols + c] = gamma(count + 1) * std::abs(double(scale)) * mag;
          }
      for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
        const std::string who = b->describe() + " " + name(s) + " count " + std::to_string(count);
        auto got = run_time_op(*b, {{rows, s.cols, x}}, rows * count, s.cols, [&](nn::Backend& be, auto& in, Tensor& out) {
          be.repeat_rows(in[0], count, scale, out);
        });
        expect_within(got, repeated, repeated_bound, who + " repeat_rows");
        if (rows % count) continue;
        got = run_time_op(*b, {{rows, s.cols, x}}, rows / count, s.cols, [&](nn::Backend& be, auto& in, Tensor& out) {
          be.sum_rows(in[0], count, scale, out);
        });
        expect_within(got, sums, sums_bound, who + " sum_rows");
      }
    }
  }
}

// Instance normalisation's bound: the mean's error (gamma_{T+1} max |x|) shifts n by that over
// sigma; the centred squares' first-order errors from it sum to zero, so the variance is within
// gamma_{T+3} relatively, sigma within half that plus its square root's own error and the
// division's (GLSL allows 3 and 2.5 ulp): n within gamma_{T+8} |n| relatively. Twice the sum of
// the two covers their second-order products.
TEST_F(OpsTest, InstanceNormAndClipAffineMatchPlainLoops) {
  const float eps = 1e-5f;
  for (const TimeShape& s : kTimeShapes) {
    const uint32_t rows = s.clips * s.frames, T = s.frames;
    auto x = uniform_values(size_t(rows) * s.cols, -2, 3, rows + 5 * s.cols);
    auto ss = uniform_values(size_t(s.clips) * 2 * s.cols, -1, 1, s.clips + s.cols);
    std::vector<double> normed(x.size()), normed_bound(x.size()), affine(x.size()), affine_bound(x.size());
    for (uint32_t k = 0; k < s.clips; ++k)
      for (uint32_t c = 0; c < s.cols; ++c) {
        auto at = [&](uint32_t t) { return (size_t(k) * T + t) * s.cols + c; };
        double mean = 0, largest = 0, var = 0;
        for (uint32_t t = 0; t < T; ++t) mean += x[at(t)] / double(T);
        for (uint32_t t = 0; t < T; ++t) {
          var += (x[at(t)] - mean) * (x[at(t)] - mean) / double(T);
          largest = std::max(largest, double(std::abs(x[at(t)])));
        }
        const double sigma = std::sqrt(var + eps);
        const double scale = ss[size_t(k) * 2 * s.cols + c], shift = ss[size_t(k) * 2 * s.cols + s.cols + c];
        for (uint32_t t = 0; t < T; ++t) {
          normed[at(t)] = (x[at(t)] - mean) / sigma;
          normed_bound[at(t)] = 2 * (gamma(T + 1) * largest / sigma + gamma(T + 8) * std::abs(normed[at(t)]));
          affine[at(t)] = x[at(t)] * (1 + scale) + shift;
          affine_bound[at(t)] = gamma(3) * (std::abs(x[at(t)] * (1 + scale)) + std::abs(shift));
        }
      }
    for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
      const std::string who = b->describe() + " " + name(s);
      auto got = run_time_op(*b, {{rows, s.cols, x}}, rows, s.cols, [&](nn::Backend& be, auto& in, Tensor& out) {
        be.instance_norm(in[0], s.frames, eps, out);
      });
      expect_within(got, normed, normed_bound, who + " instance_norm");
      got = run_time_op(*b, {{rows, s.cols, x}, {s.clips, 2 * s.cols, ss}}, rows, s.cols,
                        [&](nn::Backend& be, auto& in, Tensor& out) { be.clip_affine(in[0], in[1], s.frames, out); });
      expect_within(got, affine, affine_bound, who + " clip_affine");
    }
  }
}

// Both backends add in the order of the frames, so they differ only where a device fuses a
// product into a sum or rounds a quotient or a square root otherwise (a few ulp of each term):
// compare_backends' 1e-5 relative and 1e-6 absolute hold that with a margin.
TEST_F(OpsTest, TimeOpsAndTheirBackwardsMatchOnBothBackends) {
  for (const TimeShape& s : kTimeShapes) {
    const uint32_t rows = s.clips * s.frames, steps = s.window.steps(s.frames), width = s.window.size * s.cols;
    auto x = uniform_values(size_t(rows) * s.cols, -2, 3, rows);
    auto g = uniform_values(size_t(rows) * s.cols, -1, 1, rows + 1);
    auto gw = uniform_values(size_t(s.clips) * steps * width, -1, 1, rows + 2);
    auto ss = uniform_values(size_t(s.clips) * 2 * s.cols, -1, 1, rows + 3);
    compare_backends({{rows, s.cols, x}, {rows, s.cols, g}, {s.clips * steps, width, gw}, {s.clips, 2 * s.cols, ss}},
                     {{s.clips * steps, width}, {rows, s.cols}, {rows * 2, s.cols}, {s.clips, s.cols}, {rows, s.cols},
                      {rows, s.cols}, {rows, s.cols}, {rows, s.cols}, {s.clips, 2 * s.cols}},
                     [&](nn::Backend& b, std::vector<Tensor>& in, std::vector<Tensor>& out) {
                       b.time_windows(in[0], s.frames, s.window, out[0]);
                       b.time_windows_backward(in[2], s.frames, s.window, out[1]);
                       b.repeat_rows(in[0], 2, 1.0f, out[2]);
                       b.sum_rows(in[0], s.frames, 1.0f / float(s.frames), out[3]);
                       b.instance_norm(in[0], s.frames, 1e-5f, out[4]);
                       b.instance_norm_backward(in[0], in[1], s.frames, 1e-5f, out[5]);
                       b.clip_affine(in[0], in[3], s.frames, out[6]);
                       b.clip_affine_backward(in[0], in[3], in[1], s.frames, out[7], out[8]);
                     },
                     name(s));
  }
}

// The ops over time refuse partial clips and outputs of the wrong shape, naming what they expected.
TEST_F(OpsTest, TimeOpsRefusePartialClipsAndWrongShapes) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    Tensor x = b->alloc(64, 126), windows = b->alloc(64, 126 * 4), codes = b->alloc(2, 252);
    b->begin_plan();
    auto expect_message = [](const std::function<void()>& call, const std::string& text) {
      try {
        call();
        ADD_FAILURE() << "no error, expected one naming " << text;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
      }
    };
    expect_message([&] { b->time_windows(x, 64, {4, 2, 1}, windows); }, "dst must be 32x504");
    expect_message([&] { b->instance_norm(x, 30, 1e-5f, x); }, "whole clips of 30 frames");
    expect_message([&] { b->time_windows(x, 2, {5, 1, 0}, windows); }, "gives no step over a clip of 2 frames");
    expect_message([&] { b->clip_affine(x, codes, 16, x); }, "scale_shift must be 4x252");
    expect_message([&] { b->sum_rows(x, 0, 1.0f, codes); }, "whole clips of 0 frames");
    b->end_plan();
  }
}

// Cross-entropy against double. Its float errors: exp within (3 + 2|x|) ulp (GLSL; |x| <= 8
// here: 19 ulp), the sum of at most 17 positive terms within gamma_17, log within 2^-21
// absolutely near 1 and 3 ulp elsewhere: the loss within 4e-6 (1 + |loss|), a softmax entry
// within 4e-6 of 1 — the bound below is 1e-5 of each, for both backends.
TEST_F(OpsTest, CrossEntropyMatchesPlainLoops) {
  for (uint32_t classes : {1u, 5u, 17u}) {
    const uint32_t rows = 70;
    auto logits = uniform_values(rows * classes, -4, 4, classes);
    std::vector<float> labels(rows);
    for (uint32_t r = 0; r < rows; ++r) labels[r] = float((r * 7) % classes);
    const float scale = 0.25f;
    std::vector<double> loss(rows), loss_bound(rows), grad(size_t(rows) * classes), grad_bound(grad.size(), 1e-5 * scale);
    for (uint32_t r = 0; r < rows; ++r) {
      double sum = 0;
      for (uint32_t c = 0; c < classes; ++c) sum += std::exp(double(logits[r * classes + c]));
      loss[r] = std::log(sum) - logits[r * classes + uint32_t(labels[r])];
      loss_bound[r] = 1e-5 * (1 + std::abs(loss[r]));
      for (uint32_t c = 0; c < classes; ++c)
        grad[r * classes + c] = scale * (std::exp(double(logits[r * classes + c])) / sum - (c == labels[r] ? 1 : 0));
    }
    for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
      Tensor tl = tensor_with(*b, 1, rows, classes, logits), ty = tensor_with(*b, 1, rows, 1, labels);
      Tensor td = b->alloc(rows, classes), ts = b->alloc(rows, 1);
      b->begin_plan();
      b->cross_entropy(tl, ty, scale, td, ts);
      b->run(b->end_plan());
      const std::string who = b->describe() + " cross_entropy of " + std::to_string(classes) + " classes";
      expect_within(b->read(ts), loss, loss_bound, who + " loss");
      expect_within(b->read(td), grad, grad_bound, who + " gradient");
    }
  }
}

// The critic's ops against plain loops: frame differences (a difference and a product, each
// rounded once: 2 u of the result), a picked score through each loss (exact but for 1 +- s,
// one rounding), the activations' slopes (exact for ReLU, one product for the leaky one).
TEST_F(OpsTest, FrameDifferencesScoreLossesAndSlopesMatchPlainLoops) {
  const uint32_t frames = 7, clips = 3, cols = 5, rows = clips * frames;
  const float scale = 10.0f;
  auto x = uniform_values(rows * cols, -1, 1, 51), d = uniform_values(rows * cols, -1, 1, 52);
  std::vector<double> diff(x.size()), diff_bound(x.size()), back(x.size()), back_bound(x.size());
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < cols; ++c) {
      const uint32_t t = r % frames, i = r * cols + c;
      diff[i] = t == 0 ? 0.0 : double(scale) * (double(x[i]) - x[i - cols]);
      diff_bound[i] = 2 * kUnit * std::abs(diff[i]);
      back[i] = double(scale) * ((t > 0 ? double(d[i]) : 0.0) - (t + 1 < frames ? double(d[i + cols]) : 0.0));
      back_bound[i] = 2 * kUnit * std::abs(back[i]);
    }
  auto scores = uniform_values(rows * cols, -2, 2, 53);
  std::vector<float> labels(rows);
  for (uint32_t r = 0; r < rows; ++r) labels[r] = float((r * 3) % cols);
  auto mask = uniform_values(rows * cols, -1, 2, 54);
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    const std::string who = b->describe();
    auto got = run_time_op(*b, {{rows, cols, x}}, rows, cols, [&](nn::Backend& be, auto& in, Tensor& out) {
      be.frame_differences(in[0], frames, scale, out);
    });
    expect_within(got, diff, diff_bound, who + " frame_differences");
    got = run_time_op(*b, {{rows, cols, d}}, rows, cols, [&](nn::Backend& be, auto& in, Tensor& out) {
      be.frame_differences_backward(in[0], frames, scale, out);
    });
    expect_within(got, back, back_bound, who + " frame_differences_backward");
    for (nn::ScoreLoss loss : {nn::ScoreLoss::HingeReal, nn::ScoreLoss::HingeFake, nn::ScoreLoss::Negated}) {
      std::vector<double> values(rows), value_bound(rows), grads(size_t(rows) * cols, 0.0), zero(grads.size(), 0.0);
      for (uint32_t r = 0; r < rows; ++r) {
        const uint32_t label = uint32_t(labels[r]);
        const double s = scores[r * cols + label];
        const double v = loss == nn::ScoreLoss::HingeReal ? std::max(1 - s, 0.0)
                         : loss == nn::ScoreLoss::HingeFake ? std::max(1 + s, 0.0)
                                                            : -s;
        const double slope = loss == nn::ScoreLoss::HingeReal ? (s < 1 ? -1 : 0)
                             : loss == nn::ScoreLoss::HingeFake ? (s > -1 ? 1 : 0)
                                                                : -1;
        values[r] = v;
        value_bound[r] = kUnit * std::abs(v);
        grads[r * cols + label] = 0.5 * slope;
      }
      Tensor ts = tensor_with(*b, 1, rows, cols, scores), ty = tensor_with(*b, 1, rows, 1, labels);
      Tensor td = b->alloc(rows, cols), tl = b->alloc(rows, 1);
      b->write(td, uniform_values(rows * cols, -1, 1, 55));  // every element is written
      b->begin_plan();
      b->score_loss(ts, ty, loss, 0.5f, td, tl);
      b->run(b->end_plan());
      expect_within(b->read(tl), values, value_bound, who + " score_loss " + std::to_string(int(loss)));
      expect_within(b->read(td), grads, zero, who + " score_loss gradient " + std::to_string(int(loss)));
    }
    for (Activation act : {Activation::Relu, Activation::LeakyRelu}) {
      std::vector<double> scaled(x.size()), scaled_bound(x.size());
      for (size_t i = 0; i < x.size(); ++i) {
        scaled[i] = mask[i] > 0 ? x[i] : (act == Activation::Relu ? 0.0 : double(nn::kLeakyReluSlope) * x[i]);
        scaled_bound[i] = kUnit * std::abs(scaled[i]);
      }
      got = run_time_op(*b, {{rows, cols, x}, {rows, cols, mask}}, rows, cols, [&](nn::Backend& be, auto& in, Tensor& out) {
        be.scale_by_activation(in[0], in[1], act, out);
      });
      expect_within(got, scaled, scaled_bound, who + " scale_by_activation " + std::to_string(int(act)));
    }
  }
}

TEST_F(OpsTest, ShapeMismatchNamesTheOpAndTheShapes) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    Tensor x = b->alloc(4, 137), w = b->alloc(216, 136), bias = b->alloc(1, 216), y = b->alloc(4, 216);
    b->begin_plan();
    try {
      b->linear(x, w, bias, y, Activation::Relu);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("linear"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("4x137 and 216x136"), std::string::npos) << e.what();
    }
    // A view reaching past its buffer.
    Tensor past = y;
    past.rows = 5;
    EXPECT_THROW(b->mse(past, past, nullptr, 1, false, past, b->alloc(5, 1)), std::invalid_argument);
    b->end_plan();
  }
}

// gather_windows copies rows: both backends give exactly the table's values, windows clamped to
// each row's clip.
TEST_F(OpsTest, GatherWindowsCopiesTheRowsAroundEachIndexInsideItsClip) {
  const uint32_t rows = 10;
  // (row, first, last): clips [0, 3] and [4, 9]
  const std::vector<uint32_t> index = {0, 0, 3, 2, 0, 3, 3, 0, 3, 4, 4, 9, 7, 4, 9, 9, 4, 9};
  for (uint32_t cols : {6u, 8u})  // element by element, and in vec4s
    for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())})
      for (uint32_t window : {1u, 3u, 5u}) {
        auto table = uniform_values(rows * cols, -1, 1, 9);
        const uint32_t width = window * cols + 2;  // two columns beside the windows stay untouched
        Tensor t = tensor_with(*b, 1, rows, cols, table), i = b->alloc(6, 3);
        Tensor d = tensor_with(*b, 1, 6, width, std::vector<float>(6 * width, 7.0f));
        b->write_indices(i, index);
        b->begin_plan();
        b->gather_windows(t, i, window, d.col_range(0, window * cols));
        b->run(b->end_plan());
        auto got = b->read(d);
        for (uint32_t r = 0; r < 6; ++r) {
          for (uint32_t w = 0; w < window; ++w) {
            const int64_t want =
                std::clamp<int64_t>(int64_t(index[3 * r]) + w - (window - 1) / 2, index[3 * r + 1], index[3 * r + 2]);
            for (uint32_t c = 0; c < cols; ++c)
              ASSERT_EQ(got[r * width + w * cols + c], table[want * cols + c])
                  << b->describe() << " columns " << cols << " window " << window << " row " << r << " offset " << w;
          }
          ASSERT_EQ(got[r * width + width - 1], 7.0f) << b->describe();
        }
      }
}

// Each replay stores its values in the ring's slot named by the control block; a slot past the
// ring stores nothing.
TEST_F(OpsTest, StoreInSlotWritesTheControlsSlotOnly) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    Tensor values = b->alloc(5, 1, nn::HostAccess::Input), control = b->alloc(1, nn::kControlFloats, nn::HostAccess::Input);
    Tensor ring = b->alloc(4, 5, nn::HostAccess::Result);
    b->begin_plan();
    b->upload(values);
    b->upload(control);
    b->store_in_slot(values, control, ring);
    nn::PlanId plan = b->end_plan();
    for (uint32_t slot : {2u, 0u, 9u}) {
      b->write(values, std::vector<float>{1.0f + slot, 2, 3, 4, 5});
      b->write_control(control, {0, 0, 0, 1, 1, slot});
      b->run(plan);
    }
    auto got = b->read(ring);
    const std::vector<float> want = {1, 2, 3, 4, 5, 0, 0, 0, 0, 0, 3, 2, 3, 4, 5, 0, 0, 0, 0, 0};
    EXPECT_EQ(got, want) << b->describe();
    EXPECT_EQ(b->stats(plan).upload_bytes, (5 + nn::kControlFloats) * sizeof(float)) << b->describe();
  }
}

// What the host writes into an input tensor reaches the device at the plan's upload, each
// replay anew, in mapped memory and through staging copies alike.
TEST_F(OpsTest, UploadsBringEachReplaysInputs) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    Tensor in = b->alloc(3, 1, nn::HostAccess::Input), sum = b->alloc(1, 1, nn::HostAccess::Result);
    b->begin_plan();
    b->upload(in);
    b->segment_sums(in, 3, 1.0f, sum);
    nn::PlanId plan = b->end_plan();
    for (float base : {1.0f, 10.0f, 100.0f}) {
      b->write(in, std::vector<float>{base, 2 * base, 4 * base});
      b->run(plan);
      EXPECT_EQ(b->read(sum), std::vector<float>{7 * base}) << b->describe();
    }
    b->begin_plan();
    EXPECT_THROW(b->upload(sum), std::invalid_argument) << b->describe();  // only inputs are uploaded
    b->end_plan();
  }
}

// The GEMM writes exactly C's elements: a column-range output leaves the columns beside it.
TEST_F(OpsTest, LinearIntoAColumnRangeLeavesTheColumnsBesideIt) {
  for (nn::Backend* backend : gemm_backends()) {
    Tensor x = tensor_with(*backend, 1, 5, 4, uniform_values(20, -1, 1, 1));
    Tensor w = tensor_with(*backend, 1, 3, 4, uniform_values(12, -1, 1, 2));
    Tensor bias = tensor_with(*backend, 1, 1, 3, {0.5f, 0.5f, 0.5f});
    Tensor d = tensor_with(*backend, 1, 5, 8, std::vector<float>(40, 7.0f));
    backend->begin_plan();
    backend->linear(x, w, bias, d.col_range(0, 3), Activation::None);
    backend->run(backend->end_plan());
    auto got = backend->read(d);
    for (int r = 0; r < 5; ++r)
      for (int c = 3; c < 8; ++c) EXPECT_EQ(got[r * 8 + c], 7.0f) << backend->describe() << " row " << r << " column " << c;
  }
}

TEST_F(OpsTest, TensorsPastTheIndexLimitAreRefusedAtAlloc) {
  for (nn::Backend* b : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    try {
      b->alloc(1u << 30, 4);  // 2^32 floats: rows * ld wrapped to 0 before sizes were 64-bit
      ADD_FAILURE() << b->describe() << ": no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("at most 2^32 - 4"), std::string::npos) << e.what();
    }
  }
}

// Storage bindings cover only what an op touches: a view of a tensor larger than the device's
// largest storage binding works, the whole tensor is refused naming the limit (before any
// command is recorded, so the driver never sees an invalid descriptor).
TEST_F(OpsTest, StorageBindingsCoverTheOperandNotTheWholeBuffer) {
  auto& b = vulkan();
  const uint64_t limit = b.context().properties().limits.maxStorageBufferRange;
  if (limit > (uint64_t(256) << 20)) GTEST_SKIP() << "this device binds " << limit << " bytes: too large to exceed here";
  const uint32_t row_floats = 1 << 20, rows = uint32_t(limit / 4 / row_floats) + 1;  // one row more than fits
  Tensor table = tensor_with(b, 1, 1, 4, {1, 2, 3, 4}), index = b.alloc(rows, 3);
  b.write_indices(index, std::vector<uint32_t>(size_t(rows) * 3, 0));
  Tensor dst = b.alloc(rows, row_floats);
  b.begin_plan();
  b.gather_windows(table, index.row_range(0, 2), row_floats / 4, dst.row_range(rows - 2, 2));
  b.run(b.end_plan());
  EXPECT_EQ(b.read(dst.row_range(rows - 1, 1).col_range(row_floats - 4, 4)), (std::vector<float>{1, 2, 3, 4}));
  b.begin_plan();
  try {
    b.gather_windows(table, index, row_floats / 4, dst);
    ADD_FAILURE() << "no error";
  } catch (const compute::Error& e) {
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
  }
  b.end_plan();
}

TEST_F(OpsTest, OpsOutsideAPlanAreRefused) {
  Tensor v = cpu().alloc(1, 4), o = cpu().alloc(1, 1);
  EXPECT_THROW(cpu().segment_sums(v.col_range(0, 1), 1, 1, o), std::logic_error);
}

// A profiled plan times each op, labelled by op and output shape, within the replay's wall time;
// a plan recorded without profiling reports nothing.
TEST_F(OpsTest, ProfiledPlansTimeEachOp) {
  for (nn::Backend* backend : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    const std::string who = backend->describe().substr(0, 6);
    Tensor x = tensor_with(*backend, 1, 300, 216, uniform_values(300 * 216, -1, 1, 1));
    Tensor w = tensor_with(*backend, 1, 648, 216, uniform_values(648 * 216, -1, 1, 2));
    Tensor b = backend->alloc(1, 648), y = backend->alloc(300, 648), sums = backend->alloc(1, 1);
    auto record = [&] {
      backend->begin_plan();
      backend->linear(x, w, b, y, Activation::Relu);
      backend->segment_sums(y.col_range(0, 1), 300, 1.0f, sums);
      return backend->end_plan();
    };
    backend->set_profiling(true);
    nn::PlanId timed = record();
    backend->set_profiling(false);
    nn::PlanId plain = record();

    auto start = std::chrono::steady_clock::now();
    backend->run(timed);
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::vector<nn::OpTime> ops = backend->profile(timed);
    ASSERT_EQ(ops.size(), 2u) << who;
    EXPECT_EQ(ops[0].label, "linear 300x648") << who;
    EXPECT_EQ(ops[1].label, "segment_sums 1x1") << who;
    EXPECT_GT(ops[0].ms, 0.0) << who;  // 84 MFLOP
    EXPECT_GE(ops[1].ms, 0.0) << who;
    EXPECT_LE(ops[0].ms + ops[1].ms, wall_ms) << who;

    backend->run(plain);
    EXPECT_TRUE(backend->profile(plain).empty()) << who;
  }
}

// free(): a tensor a live plan uses is refused, naming the plan; freed tensors and plans are
// refused wherever they are used; live_tensors() counts what is left.
TEST_F(OpsTest, FreedTensorsAndPlansAreReleasedAndRefused) {
  for (nn::Backend* backend : {static_cast<nn::Backend*>(&cpu()), static_cast<nn::Backend*>(&vulkan())}) {
    const std::string who = backend->describe().substr(0, 6);
    const size_t before = backend->live_tensors();
    Tensor v = tensor_with(*backend, 1, 4, 8, uniform_values(32, -1, 1, 3)), sums = backend->alloc(1, 1);
    EXPECT_EQ(backend->live_tensors(), before + 2) << who;
    backend->begin_plan();
    backend->segment_sums(v.col_range(0, 1), 4, 1.0f, sums);
    nn::PlanId plan = backend->end_plan();
    backend->run(plan);
    try {
      backend->free(v.row_range(1, 2));  // a view frees the whole allocation: refused all the same
      ADD_FAILURE() << who << ": a tensor in use was freed";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("used by plan " + std::to_string(plan)), std::string::npos) << e.what();
    }
    backend->free(plan);
    EXPECT_THROW(backend->run(plan), std::invalid_argument) << who;
    EXPECT_THROW(backend->free(plan), std::invalid_argument) << who;
    backend->free(v);
    backend->free(sums);
    EXPECT_EQ(backend->live_tensors(), before) << who;
    try {
      backend->read(v);
      ADD_FAILURE() << who << ": a freed tensor was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("was freed"), std::string::npos) << e.what();
    }
    EXPECT_THROW(backend->free(v), std::invalid_argument) << who;
    backend->begin_plan();
    EXPECT_THROW(backend->segment_sums(v.col_range(0, 1), 4, 1.0f, sums), std::invalid_argument) << who;
    backend->end_plan();
  }
}

}  // namespace
}  // namespace emovae
