#include "host/nn/cpu_backend.h"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <optional>

#include "host/nn/blas.h"
#include "host/nn/philox.h"

namespace emovae::nn {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using View = Eigen::Map<RowMatrix, Eigen::Unaligned, Eigen::OuterStride<>>;
using Row = Eigen::Map<Eigen::ArrayXf>;  // one row of a tensor, contiguous

constexpr uint32_t kMinBlockRows = 8;

View view(float* base, const Tensor& t, uint32_t g) {
  return View(base + uint64_t(g) * t.group_stride, t.rows, t.cols, Eigen::OuterStride<>(t.ld));
}

struct Control {
  uint64_t seed, step;
  float lr, correction1, correction2;
  uint32_t slot;
};

Control read_control(const float* p) {
  uint32_t w[kControlFloats];
  std::memcpy(w, p, sizeof(w));
  return {uint64_t(w[0]) | uint64_t(w[1]) << 32, uint64_t(w[2]) | uint64_t(w[3]) << 32,
          std::bit_cast<float>(w[4]), std::bit_cast<float>(w[5]), std::bit_cast<float>(w[6]), w[7]};
}

uint32_t index_at(const float* p) { return std::bit_cast<uint32_t>(*p); }

// The sum of term(i) for i < n in the order of shaders/reduce.glsl: lane t of kLanes adds the
// terms i = t, t + kLanes, ... in turn, then the lanes are added pairwise in a fixed tree.
// mse.comp reduces over 16 lanes, the other kernels over 64.
template <uint32_t kLanes = 64, class Term>
float tree_sum(uint32_t n, Term term) {
  float lanes[kLanes] = {};
  for (uint32_t i = 0; i < n; ++i) lanes[i % kLanes] += term(i);
  for (uint32_t stride = kLanes / 2; stride > 0; stride /= 2)
    for (uint32_t t = 0; t < stride; ++t) lanes[t] += lanes[t + stride];
  return lanes[0];
}

struct ColumnStats {
  float mean, sigma;
};

// Per-column mean and sqrt(biased variance + eps), in two passes, as adain.comp computes them.
ColumnStats column_stats(const float* p, const Tensor& t, uint32_t c, float eps) {
  const float mean = tree_sum(t.rows, [&](uint32_t r) { return p[uint64_t(r) * t.ld + c]; }) / float(t.rows);
  const float sq = tree_sum(t.rows, [&](uint32_t r) {
    const float d = p[uint64_t(r) * t.ld + c] - mean;
    return d * d;
  });
  return {mean, std::sqrt(sq / float(t.rows) + eps)};
}

// Runs task(g, first, count) over every group and a fixed partition of `rows` into blocks of
// at least `min_rows`: as many blocks per group as threads, or, where the groups share the
// threads out evenly, that share (a grouped layer with as many groups as threads: one block
// each, the larger calls the faster; smaller blocks were measured to slow the products more
// than they helped on a loaded machine). Eigen's own multi-threaded GEMM gives results that vary
// from run to run; single-threaded calls on fixed blocks are deterministic for a given thread
// count, whichever thread runs a block.
template <class Task>
void parallel_blocks(ThreadPool& pool, uint32_t groups, uint32_t rows, Task task, uint32_t min_rows = kMinBlockRows) {
  const uint32_t threads = uint32_t(pool.threads());
  const uint32_t share = groups > 0 && threads % groups == 0 ? threads / groups : threads;
  const uint32_t blocks = std::max<uint32_t>(1, std::min<uint32_t>(share, (rows + min_rows - 1) / min_rows));
  const uint32_t per_block = (rows + blocks - 1) / blocks;
  pool.run(groups * blocks, [&](uint32_t t) {
    const uint32_t g = t / blocks, first = (t % blocks) * per_block;
    if (first < rows) task(g, first, std::min(per_block, rows - first));
  });
}

// task(r) for every row r < rows, over the same blocks: for ops whose rows are independent.
template <class RowTask>
void parallel_rows(ThreadPool& pool, uint32_t rows, RowTask task) {
  parallel_blocks(pool, 1, rows, [&](uint32_t, uint32_t first, uint32_t count) {
    for (uint32_t r = first; r < first + count; ++r) task(r);
  });
}

}  // namespace

CpuBackend::CpuBackend(int threads, bool use_system_blas)
    : pool_(std::make_unique<ThreadPool>(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency())))),
      blas_(use_system_blas ? system_blas() : nullptr) {
  Eigen::setNbThreads(1);  // parallelism comes from parallel_blocks
}

CpuBackend::~CpuBackend() = default;

std::string CpuBackend::describe() const {
  const std::string products = blas_ ? blas_->describe
                                     : "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
                                           std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION);
  return "cpu (" + products + ", " + std::to_string(pool_->threads()) + " threads)";
}

// A row of an untransposed A (the rows of a clip or a batch) must come out the same whatever
// the number of rows it is computed with: a clip alone and in a batch plan, blocks of any thread
// count (a test checks every layer shape). Each library keeps to that only for some row counts:
// - OpenBLAS's general kernels for any count, but it takes other kernels for small calls: its
//   "small matrix" ones where m n k <= 1e6 (AVX-512 CPUs), its "direct" one for row-major
//   untransposed calls with m n k < 7.3e6. So calls are made in the column-major form (the same
//   product, C^T = op(B)^T op(A)^T; the direct kernel is row-major only) with enough rows for
//   m n k to reach twice the small kernels' bound (16 rows for a 216 x 648 layer), and products
//   that would need more than kBlasMaxMinRows for it go to Eigen (a few MFLOP: layers of the
//   latent's width).
// - Eigen's for whole panels of rows (its register blocks): a last partial panel is summed by
//   other code. Rows go in multiples of kEigenPanel (a multiple of its panels on any x86).
// The rows past the last whole call go in one call of their own, padded with zero rows.
constexpr uint32_t kBlasMaxMinRows = 128, kEigenPanel = 16;
constexpr double kBlasMinWork = 2e6;

namespace {

// The fewest rows of an untransposed call to OpenBLAS of this n and k, a multiple of 16; past
// kBlasMaxMinRows, kBlasMaxMinRows + 1 (the product is Eigen's).
uint32_t blas_min_rows(uint32_t n, uint32_t k) {
  const double rows = std::ceil(kBlasMinWork / (double(n) * std::max(k, 1u)));
  return rows > kBlasMaxMinRows ? kBlasMaxMinRows + 1 : (uint32_t(rows) + 15) / 16 * 16;
}

// One call: by `blas` where given, else by Eigen.
void call_product(const Blas* blas, const float* a, uint32_t lda, bool trans_a, const float* b, uint32_t ldb,
                  bool trans_b, float* c, uint32_t ldc, uint32_t m, uint32_t n, uint32_t k) {
  if (blas) {
    blas->sgemm(kCblasColMajor, trans_b ? kCblasTrans : kCblasNoTrans, trans_a ? kCblasTrans : kCblasNoTrans, int(n),
                int(m), int(k), 1.0f, b, int(ldb), a, int(lda), 0.0f, c, int(ldc));
    return;
  }
  const View A(const_cast<float*>(a), trans_a ? k : m, trans_a ? m : k, Eigen::OuterStride<>(lda));
  const View B(const_cast<float*>(b), trans_b ? n : k, trans_b ? k : n, Eigen::OuterStride<>(ldb));
  View C(c, m, n, Eigen::OuterStride<>(ldc));
  if (trans_a && trans_b) C.noalias() = A.transpose() * B.transpose();
  else if (trans_a) C.noalias() = A.transpose() * B;
  else if (trans_b) C.noalias() = A * B.transpose();
  else C.noalias() = A * B;
}

}  // namespace

bool CpuBackend::takes_blas(bool trans_a, uint32_t n, uint32_t k) const {
  return blas_ && (trans_a || blas_min_rows(n, k) <= kBlasMaxMinRows);
}

uint32_t CpuBackend::product_rows(uint32_t n, uint32_t k) const {
  return takes_blas(false, n, k) ? blas_min_rows(n, k) : kEigenPanel;
}

void CpuBackend::product(const float* a, uint32_t lda, bool trans_a, const float* b, uint32_t ldb, bool trans_b,
                         float* c, uint32_t ldc, uint32_t m, uint32_t n, uint32_t k) const {
  if (m == 0 || n == 0) return;
  const Blas* blas = takes_blas(trans_a, n, k) ? blas_ : nullptr;
  if (trans_a) {  // A^T: its rows are the product's output features (the weight gradients), not frames
    call_product(blas, a, lda, true, b, ldb, trans_b, c, ldc, m, n, k);
    return;
  }
  const uint32_t padded_rows = product_rows(n, k);
  const uint32_t whole = blas ? (m >= padded_rows ? m : 0) : m - m % padded_rows;
  if (whole > 0) call_product(blas, a, lda, false, b, ldb, trans_b, c, ldc, whole, n, k);
  if (whole == m) return;
  const uint32_t rest = m - whole;
  thread_local std::vector<float> tile_a, tile_c;
  tile_a.assign(size_t(padded_rows) * k, 0.0f);
  tile_c.resize(size_t(padded_rows) * n);
  for (uint32_t r = 0; r < rest; ++r) std::copy_n(a + uint64_t(whole + r) * lda, k, tile_a.data() + size_t(r) * k);
  call_product(blas, tile_a.data(), std::max(k, 1u), false, b, ldb, trans_b, tile_c.data(), n, padded_rows, n, k);
  for (uint32_t r = 0; r < rest; ++r) std::copy_n(tile_c.data() + size_t(r) * n, n, c + uint64_t(whole + r) * ldc);
}

uint32_t CpuBackend::create_buffer(uint64_t floats, HostAccess) {
  buffers_.emplace_back(std::max<uint64_t>(floats, 4), 0.0f);
  return static_cast<uint32_t>(buffers_.size() - 1);
}

void CpuBackend::write_dense(const Tensor& t, std::span<const float> dense) {
  float* p = data(t);
  size_t i = 0;
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) p[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c] = dense[i++];
}

std::vector<float> CpuBackend::read_dense(const Tensor& t) {
  std::vector<float> out;
  out.reserve(t.elements());
  const float* p = data(t);
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) out.push_back(p[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c]);
  return out;
}

PlanId CpuBackend::end_recording() {
  op_ms_.emplace_back(profiling() ? recording_.size() : 0, 0.0);
  plans_.push_back(std::move(recording_));
  recording_.clear();
  return static_cast<PlanId>(plans_.size() - 1);
}

void CpuBackend::release_plan(PlanId plan) {
  std::vector<std::function<void()>>().swap(plans_.at(plan));
  std::vector<double>().swap(op_ms_.at(plan));
}

void CpuBackend::submit_plan(PlanId plan) {
  auto& ops = plans_.at(plan);
  std::vector<double>& ms = op_ms_.at(plan);
  if (ms.empty()) {
    for (auto& op : ops) op();
    return;
  }
  using Clock = std::chrono::steady_clock;
  for (size_t i = 0; i < ops.size(); ++i) {
    auto start = Clock::now();
    ops[i]();
    ms[i] = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  }
}

void CpuBackend::record_upload(const Tensor&) {
  recording_.push_back([] {});  // the host wrote it where the ops read it
}

void CpuBackend::record_gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst) {
  recording_.push_back([=, this] {
    const float* idx = data(index);
    const int64_t half = (int64_t(window) - 1) / 2;
    parallel_rows(*pool_, dst.rows, [&](uint32_t r) {
      const int64_t p = index_at(idx + uint64_t(r) * index.ld), first = index_at(idx + uint64_t(r) * index.ld + 1),
                    last = index_at(idx + uint64_t(r) * index.ld + 2);
      for (uint32_t w = 0; w < window; ++w) {
        const int64_t row = std::clamp(p + int64_t(w) - half, first, last);
        std::copy_n(data(table) + uint64_t(row) * table.ld, table.cols,
                    data(dst) + uint64_t(r) * dst.ld + uint64_t(w) * table.cols);
      }
    });
  });
}

void CpuBackend::record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) {
  recording_.push_back([=, this] {
    parallel_blocks(*pool_, x.groups, x.rows, [&](uint32_t g, uint32_t first, uint32_t count) {
      auto Y = view(data(y), y, g).middleRows(first, count);
      product(&view(data(x), x, g)(first, 0), x.ld, false, view(data(w), w, g).data(), w.ld, true, Y.data(), y.ld, count,
              y.cols, x.cols);
      // Bias and activation in one pass over each row (the same operations as two), a row at a
      // time: as a contiguous array Eigen vectorizes it (tanh too), as a strided block it did not.
      const Row bias(view(data(b), b, g).data(), y.cols);
      for (uint32_t r = 0; r < count; ++r) {
        Row out(Y.row(r).data(), y.cols);
        if (act == Activation::Relu) out = (out + bias).max(0.0f);
        else if (act == Activation::Tanh) out = (out + bias).tanh();
        else if (act == Activation::LeakyRelu) {
          out += bias;
          out = out.max(kLeakyReluSlope * out);
        } else out += bias;
      }
    }, product_rows(y.cols, x.cols));
  });
}

void CpuBackend::record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                              const Tensor* activation_output, Activation activation) {
  std::optional<Tensor> mask;
  if (activation_output) mask = *activation_output;
  const float slope = activation == Activation::LeakyRelu ? kLeakyReluSlope : 0.0f;
  recording_.push_back([=, this] {
    parallel_blocks(*pool_, dy.groups, dy.rows, [&](uint32_t g, uint32_t first, uint32_t count) {
      auto DX = view(data(dx), dx, g).middleRows(first, count);
      product(&view(data(dy), dy, g)(first, 0), dy.ld, false, view(data(w), w, g).data(), w.ld, false, DX.data(), dx.ld,
              count, dx.cols, dy.cols);
      if (mask)
        for (uint32_t r = 0; r < count; ++r) {
          Row out(DX.row(r).data(), dx.cols);
          out = (Row(&view(data(*mask), *mask, g)(first + r, 0), dx.cols) > 0.0f).select(out, slope * out);
        }
    }, product_rows(dx.cols, dy.cols));
  });
}

void CpuBackend::record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw, const Tensor& db) {
  recording_.push_back([=, this] {
    // Blocks of dW's rows: the output features, i.e. columns of dY.
    parallel_blocks(*pool_, dy.groups, dw.rows, [&](uint32_t g, uint32_t first, uint32_t count) {
      auto DY = view(data(dy), dy, g).middleCols(first, count);
      product(DY.data(), dy.ld, true, view(data(x), x, g).data(), x.ld, false, &view(data(dw), dw, g)(first, 0), dw.ld,
              count, dw.cols, dy.rows);
      view(data(db), db, g).row(0).segment(first, count) = DY.colwise().sum();
    });
  });
}

void CpuBackend::record_onehot(const Tensor& labels, const Tensor& dst) {
  recording_.push_back([=, this] {
    const float* l = data(labels);
    float* d = data(dst);
    parallel_rows(*pool_, dst.rows, [&](uint32_t r) {
      for (uint32_t c = 0; c < dst.cols; ++c) d[r * dst.ld + c] = (float(c) == l[r * labels.ld]) ? 1.0f : 0.0f;
    });
  });
}

void CpuBackend::record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream, const Tensor& eps,
                                       const Tensor& z, const Tensor& kl_rows) {
  recording_.push_back([=, this] {
    Control ctl = read_control(data(control));
    const uint32_t latent = eps.cols;
    const float* s = data(stats);
    parallel_rows(*pool_, stats.rows, [&](uint32_t r) {
      float kl = 0;
      for (uint32_t c = 0; c < latent; ++c) {
        float mu = s[r * stats.ld + c], logvar = s[r * stats.ld + latent + c];
        float e = normal_draw(ctl.seed, ctl.step, stream, r * latent + c);
        data(eps)[r * eps.ld + c] = e;
        data(z)[r * z.ld + c] = mu + std::exp(0.5f * logvar) * e;
        kl += 1.0f + logvar - mu * mu - std::exp(logvar);
      }
      data(kl_rows)[r * kl_rows.ld] = -0.5f * kl;
    });
  });
}

void CpuBackend::record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz,
                                                float kl_scale, const Tensor& dstats) {
  recording_.push_back([=, this] {
    const uint32_t latent = eps.cols;
    const float* s = data(stats);
    float* d = data(dstats);
    parallel_rows(*pool_, stats.rows, [&](uint32_t r) {
      for (uint32_t c = 0; c < latent; ++c) {
        float mu = s[r * stats.ld + c], logvar = s[r * stats.ld + latent + c];
        float g = data(dz)[r * dz.ld + c], e = data(eps)[r * eps.ld + c];
        d[r * dstats.ld + c] = g + kl_scale * mu;
        d[r * dstats.ld + latent + c] = g * 0.5f * std::exp(0.5f * logvar) * e + kl_scale * 0.5f * (std::exp(logvar) - 1.0f);
      }
    });
  });
}

void CpuBackend::record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) {
  recording_.push_back([=, this] {
    const float* px = data(x);
    float* po = data(out);
    for (uint32_t c = 0; c < x.cols; ++c) {
      ColumnStats sx = column_stats(px, x, c, eps), sy = column_stats(data(y), y, c, eps);
      for (uint32_t r = 0; r < x.rows; ++r) {
        float v = px[r * x.ld + c];
        po[r * out.ld + c] = (1.0f - alpha) * v + alpha * (sy.sigma * ((v - sx.mean) / sx.sigma) + sy.mean);
      }
    }
  });
}

void CpuBackend::record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& dout,
                                       const Tensor& dx, const Tensor& dy) {
  recording_.push_back([=, this] {
    const float *px = data(x), *py = data(y), *pg = data(dout);
    float *pdx = data(dx), *pdy = data(dy);
    for (uint32_t c = 0; c < x.cols; ++c) {
      ColumnStats sx = column_stats(px, x, c, eps), sy = column_stats(py, y, c, eps);
      auto g = [&](uint32_t r) { return pg[uint64_t(r) * dout.ld + c]; };
      auto n = [&](uint32_t r) { return (px[uint64_t(r) * x.ld + c] - sx.mean) / sx.sigma; };
      const float sum_g = tree_sum(x.rows, g);
      const float sum_gn = tree_sum(x.rows, [&](uint32_t r) { return g(r) * n(r); });
      const float rows = float(x.rows);
      const float mean_g = sum_g / rows, mean_gn = sum_gn / rows;
      for (uint32_t r = 0; r < x.rows; ++r)
        pdx[uint64_t(r) * dx.ld + c] += (1.0f - alpha) * g(r) + alpha * sy.sigma / sx.sigma * (g(r) - mean_g - n(r) * mean_gn);
      const float d_sigma_y = alpha * sum_gn, d_mean_y = alpha * sum_g;
      const float yrows = float(y.rows);
      for (uint32_t r = 0; r < y.rows; ++r)
        pdy[uint64_t(r) * dy.ld + c] += d_mean_y / yrows + d_sigma_y * (py[uint64_t(r) * y.ld + c] - sy.mean) / (yrows * sy.sigma);
    }
  });
}

void CpuBackend::record_mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale,
                            bool through_tanh, const Tensor& dy, const Tensor& sq_rows) {
  std::optional<Tensor> weights;
  if (row_weights) weights = *row_weights;
  recording_.push_back([=, this] {
    const float *py = data(y), *pt = data(target);
    float *pd = data(dy), *ps = data(sq_rows);
    parallel_rows(*pool_, y.rows, [&](uint32_t r) {
      const float* yrow = py + uint64_t(r) * y.ld;
      const float* trow = pt + uint64_t(r % target.rows) * target.ld;
      const float w = weights ? data(*weights)[uint64_t(r) * weights->ld] : 1.0f;
      for (uint32_t c = 0; c < y.cols; ++c) {
        const float v = yrow[c];
        float grad = w * grad_scale * 2.0f * (v - trow[c]);
        if (through_tanh) grad *= 1.0f - v * v;
        pd[uint64_t(r) * dy.ld + c] = grad;
      }
      const float sum = tree_sum<16>(y.cols, [&](uint32_t c) {
        const float diff = yrow[c] - trow[c];
        return diff * diff;
      });
      ps[uint64_t(r) * sq_rows.ld] = w * sum;
    });
  });
}

void CpuBackend::record_cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale,
                                      const Tensor& d_logits, const Tensor& loss_rows) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, logits.rows, [&](uint32_t r) {
      const float* l = data(logits) + uint64_t(r) * logits.ld;
      float* d = data(d_logits) + uint64_t(r) * d_logits.ld;
      const float label = data(labels)[uint64_t(r) * labels.ld];
      float top = l[0];
      for (uint32_t c = 1; c < logits.cols; ++c) top = std::max(top, l[c]);
      float sum = 0.0f, picked = 0.0f;
      for (uint32_t c = 0; c < logits.cols; ++c) {
        sum += std::exp(l[c] - top);
        if (float(c) == label) picked = l[c] - top;
      }
      for (uint32_t c = 0; c < logits.cols; ++c)
        d[c] = grad_scale * (std::exp(l[c] - top) / sum - (float(c) == label ? 1.0f : 0.0f));
      data(loss_rows)[uint64_t(r) * loss_rows.ld] = std::log(sum) - picked;
    });
  });
}

void CpuBackend::record_add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out) {
  recording_.push_back([=, this] {
    const float *pa = data(a), *pb = data(b);
    float* po = data(out);
    auto add = [&](uint64_t row_a, uint64_t row_b, uint64_t row_out, uint32_t first, uint32_t count) {
      for (uint32_t c = first; c < first + count; ++c) {
        const float product = scale * pb[row_b + c];  // rounded before the sum, as the shader's
        po[row_out + c] = pa[row_a + c] + product;
      }
    };
    // A single long row (a model's flat gradients) goes in blocks of columns, other tensors by rows.
    if (a.rows == 1)
      parallel_blocks(*pool_, 1, a.cols, [&](uint32_t, uint32_t first, uint32_t count) { add(0, 0, 0, first, count); });
    else
      parallel_rows(*pool_, a.rows,
                    [&](uint32_t r) { add(uint64_t(r) * a.ld, uint64_t(r) * b.ld, uint64_t(r) * out.ld, 0, a.cols); });
  });
}

void CpuBackend::record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) {
  recording_.push_back([=, this] {
    const float* pv = data(values);
    for (uint32_t k = 0; k < out.rows; ++k)
      data(out)[uint64_t(k) * out.ld] =
          scale * tree_sum(segment, [&](uint32_t i) { return pv[(uint64_t(k) * segment + i) * values.ld]; });
  });
}

void CpuBackend::record_store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring) {
  recording_.push_back([=, this] {
    const uint32_t slot = read_control(data(control)).slot;
    if (slot >= ring.rows) return;  // as the kernel: a slot outside the ring stores nothing
    for (uint32_t k = 0; k < values.rows; ++k) data(ring)[uint64_t(slot) * ring.ld + k] = data(values)[uint64_t(k) * values.ld];
  });
}

void CpuBackend::record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                             const Tensor& control, const AdamConfig& config) {
  recording_.push_back([=, this] {
    Control ctl = read_control(data(control));
    // Element-wise Eigen arrays over one block per thread: vectorized, and the same result
    // whatever the blocking. The moments of a parameter whose gradient stays zero (a dead ReLU
    // unit) decay geometrically into the denormal range, which x86 computes on ~100x slower:
    // both backends set them to zero there instead (adam.comp does the same).
    // Each block goes in chunks that stay in the L1 cache between the five statements (each is a
    // pass of its own), so the parameters and moments are read from memory once.
    constexpr uint32_t kChunk = 1024;
    parallel_blocks(*pool_, 1, params.cols, [&](uint32_t, uint32_t block_first, uint32_t block_count) {
      for (uint32_t first = block_first; first < block_first + block_count; first += kChunk) {
        const uint32_t count = std::min(kChunk, block_first + block_count - first);
        using Flat = Eigen::Map<Eigen::ArrayXf>;
        Flat theta(data(params) + first, count), m1(data(m) + first, count), m2(data(v) + first, count);
        Eigen::Map<const Eigen::ArrayXf> g(data(grads) + first, count);
        const float smallest_normal = std::numeric_limits<float>::min();
        m1 = config.beta1 * m1 + (1.0f - config.beta1) * g;
        m1 = (m1.abs() < smallest_normal).select(0.0f, m1);
        m2 = config.beta2 * m2 + (1.0f - config.beta2) * g.square();
        m2 = (m2.abs() < smallest_normal).select(0.0f, m2);
        theta -= ctl.lr * (m1 / ctl.correction1) / ((m2 / ctl.correction2).sqrt() + config.epsilon);
      }
    });
  });
}

// The ops over time: rows of an output are independent of each other, so they go over the row
// blocks (of frames, or of clips for the ops that reduce over a clip's frames); each sum is
// taken in order of the frames, a column per lane of Eigen's vectors, as the kernels add.
void CpuBackend::record_time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst) {
  recording_.push_back([=, this] {
    const uint32_t steps = window.steps(frames);
    parallel_rows(*pool_, dst.rows, [&](uint32_t r) {
      const uint32_t clip = r / steps, step = r % steps;
      for (uint32_t j = 0; j < window.size; ++j) {
        const int64_t t = int64_t(step) * window.stride + j - window.padding;
        auto out = row(dst, r, j * x.cols, x.cols);
        if (t < 0 || t >= frames) out = 0.0f;
        else out = row(x, uint64_t(clip) * frames + t);
      }
    });
  });
}

void CpuBackend::record_time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window,
                                              const Tensor& dx) {
  recording_.push_back([=, this] {
    const uint32_t steps = window.steps(frames);
    parallel_rows(*pool_, dx.rows, [&](uint32_t r) {
      const uint32_t clip = r / frames, t = r % frames;
      auto sum = row(dx, r);
      sum = 0.0f;
      for (uint32_t j = 0; j < window.size; ++j) {
        const int64_t reach = int64_t(t) + window.padding - j;  // step * stride, for the step whose window j holds t
        if (reach < 0 || reach % window.stride || reach / window.stride >= steps) continue;
        sum += row(d_windows, uint64_t(clip) * steps + reach / window.stride, j * dx.cols, dx.cols);
      }
    });
  });
}

void CpuBackend::record_repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, dst.rows, [&](uint32_t r) { row(dst, r) = scale * row(x, r / count); });
  });
}

void CpuBackend::record_sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, dst.rows, [&](uint32_t r) {
      auto sum = row(dst, r);
      sum = 0.0f;
      for (uint32_t i = 0; i < count; ++i) sum += row(x, uint64_t(r) * count + i);
      sum *= scale;
    });
  });
}

namespace {

// Each column's mean and sqrt(biased variance + eps) over `frames` rows, in two passes in order
// of the frames (instance_norm.glsl's clip_stats adds in this order).
struct ClipStats {
  Eigen::ArrayXf mean, sigma;
};
template <class RowOf>
ClipStats clip_stats(RowOf row_of, uint32_t frames, uint32_t cols, float eps) {
  ClipStats s{Eigen::ArrayXf::Zero(cols), Eigen::ArrayXf::Zero(cols)};
  for (uint32_t t = 0; t < frames; ++t) s.mean += row_of(t);
  s.mean /= float(frames);
  for (uint32_t t = 0; t < frames; ++t) s.sigma += (row_of(t) - s.mean).square();
  s.sigma = (s.sigma / float(frames) + eps).sqrt();
  return s;
}

}  // namespace

void CpuBackend::record_instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows / frames, [&](uint32_t clip) {
      const uint64_t first = uint64_t(clip) * frames;
      const ClipStats s = clip_stats([&](uint32_t t) { return row(x, first + t); }, frames, x.cols, eps);
      for (uint32_t t = 0; t < frames; ++t) row(dst, first + t) = (row(x, first + t) - s.mean) / s.sigma;
    });
  });
}

void CpuBackend::record_instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps,
                                               const Tensor& dx) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows / frames, [&](uint32_t clip) {
      const uint64_t first = uint64_t(clip) * frames;
      const ClipStats s = clip_stats([&](uint32_t t) { return row(x, first + t); }, frames, x.cols, eps);
      Eigen::ArrayXf sum_g = Eigen::ArrayXf::Zero(x.cols), sum_gn = Eigen::ArrayXf::Zero(x.cols);
      for (uint32_t t = 0; t < frames; ++t) sum_g += row(d_out, first + t);
      for (uint32_t t = 0; t < frames; ++t) sum_gn += row(d_out, first + t) * ((row(x, first + t) - s.mean) / s.sigma);
      const Eigen::ArrayXf mean_g = sum_g / float(frames), mean_gn = sum_gn / float(frames);
      for (uint32_t t = 0; t < frames; ++t)
        row(dx, first + t) =
            (row(d_out, first + t) - mean_g - ((row(x, first + t) - s.mean) / s.sigma) * mean_gn) / s.sigma;
    });
  });
}

void CpuBackend::record_clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows, [&](uint32_t r) {
      const uint32_t clip = r / frames;
      row(dst, r) = row(x, r) * (1.0f + row(scale_shift, clip, 0, x.cols)) + row(scale_shift, clip, x.cols, x.cols);
    });
  });
}

void CpuBackend::record_clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out,
                                             uint32_t frames, const Tensor& dx, const Tensor& d_scale_shift) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows / frames, [&](uint32_t clip) {
      const uint64_t first = uint64_t(clip) * frames;
      const Eigen::ArrayXf gain = 1.0f + row(scale_shift, clip, 0, x.cols);
      auto d_scale = row(d_scale_shift, clip, 0, x.cols), d_shift = row(d_scale_shift, clip, x.cols, x.cols);
      d_scale = 0.0f;
      d_shift = 0.0f;
      for (uint32_t t = 0; t < frames; ++t) {
        d_scale += row(d_out, first + t) * row(x, first + t);
        d_shift += row(d_out, first + t);
        row(dx, first + t) = row(d_out, first + t) * gain;  // last: dx may be d_out
      }
    });
  });
}

void CpuBackend::record_frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows, [&](uint32_t r) {
      if (r % frames == 0) row(dst, r) = 0.0f;
      else row(dst, r) = scale * (row(x, r) - row(x, r - 1));
    });
  });
}

void CpuBackend::record_frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale,
                                                   const Tensor& dx) {
  recording_.push_back([=, this] {
    const uint32_t cols = dx.cols;
    parallel_rows(*pool_, dx.rows, [&](uint32_t r) {
      const uint32_t t = r % frames;
      const Eigen::ArrayXf zero = Eigen::ArrayXf::Zero(cols);
      const Eigen::ArrayXf own = t > 0 ? Eigen::ArrayXf(row(d_differences, r)) : zero;
      const Eigen::ArrayXf next = t + 1 < frames ? Eigen::ArrayXf(row(d_differences, r + 1)) : zero;
      row(dx, r) = scale * (own - next);
    });
  });
}

void CpuBackend::record_score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale,
                                   const Tensor& d_scores, const Tensor& loss_rows) {
  recording_.push_back([=, this] {
    parallel_rows(*pool_, scores.rows, [&](uint32_t r) {
      const uint32_t label = uint32_t(data(labels)[uint64_t(r) * labels.ld]);
      const float s = data(scores)[uint64_t(r) * scores.ld + label];
      float value, slope;
      if (loss == ScoreLoss::HingeReal) value = std::max(1.0f - s, 0.0f), slope = s < 1.0f ? -1.0f : 0.0f;
      else if (loss == ScoreLoss::HingeFake) value = std::max(1.0f + s, 0.0f), slope = s > -1.0f ? 1.0f : 0.0f;
      else value = -s, slope = -1.0f;
      row(d_scores, r) = 0.0f;
      data(d_scores)[uint64_t(r) * d_scores.ld + label] = grad_scale * slope;
      data(loss_rows)[uint64_t(r) * loss_rows.ld] = value;
    });
  });
}

void CpuBackend::record_scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation,
                                            const Tensor& dst) {
  const float slope = activation == Activation::LeakyRelu ? kLeakyReluSlope : 0.0f;
  recording_.push_back([=, this] {
    parallel_rows(*pool_, x.rows, [&](uint32_t r) {
      auto in = row(x, r);
      row(dst, r) = (row(activation_output, r) > 0.0f).select(in, slope * in);
    });
  });
}

}  // namespace emovae::nn
