#pragma once
// The reference backend: every op in plain Eigen on the host. A plan is the list of recorded
// closures, run in order.
#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <memory>

#include "host/nn/backend.h"
#include "host/nn/thread_pool.h"

namespace emovae::nn {

struct Blas;

class CpuBackend final : public Backend {
 public:
  // threads 0: one per core. system_blas: the products by the system's BLAS where one is found
  // (nn/blas.h), else by Eigen.
  explicit CpuBackend(int threads = 0, bool system_blas = true);
  ~CpuBackend() override;
  std::string describe() const override;

  float* data(const Tensor& t) { return buffers_.at(t.buffer).data() + t.offset; }
  // Columns [first, first + count) of row r (all of them by default), as an Eigen array.
  Eigen::Map<Eigen::ArrayXf> row(const Tensor& t, uint64_t r, uint32_t first = 0, uint32_t count = UINT32_MAX) {
    return {data(t) + r * t.ld + first, std::min(count, t.cols - first)};
  }

 protected:
  uint32_t create_buffer(uint64_t floats, HostAccess access) override;
  void write_dense(const Tensor& t, std::span<const float> dense) override;
  std::vector<float> read_dense(const Tensor& t) override;
  void begin_recording() override { recording_.clear(); }
  PlanId end_recording() override;
  void submit_plan(PlanId plan) override;
  void wait_plan(PlanId) override {}
  PlanStats plan_stats(PlanId) const override { return {}; }
  void release_buffer(uint32_t buffer) override { AlignedFloats().swap(buffers_.at(buffer)); }
  void release_plan(PlanId plan) override;
  size_t buffer_count() const override { return buffers_.size(); }
  void record_upload(const Tensor& t) override;
  void record_gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst) override;
  void record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) override;
  void record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                    const Tensor* activation_output, Activation activation) override;
  void record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw, const Tensor& db) override;
  void record_onehot(const Tensor& labels, const Tensor& dst) override;
  void record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream, const Tensor& eps,
                             const Tensor& z, const Tensor& kl_rows) override;
  void record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz, float kl_scale,
                                      const Tensor& dstats) override;
  void record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) override;
  void record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& dout,
                             const Tensor& dx, const Tensor& dy) override;
  void record_mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale,
                  bool through_tanh, const Tensor& dy, const Tensor& sq_rows) override;
  void record_cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale, const Tensor& d_logits,
                            const Tensor& loss_rows) override;
  void record_add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out) override;
  void record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) override;
  void record_store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring) override;
  void record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                   const Tensor& control, const AdamConfig& config) override;
  void record_time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst) override;
  void record_time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window,
                                    const Tensor& dx) override;
  void record_repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) override;
  void record_sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) override;
  void record_instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst) override;
  void record_instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps,
                                     const Tensor& dx) override;
  void record_clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst) override;
  void record_clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out, uint32_t frames,
                                   const Tensor& dx, const Tensor& d_scale_shift) override;
  void record_frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst) override;
  void record_frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale,
                                         const Tensor& dx) override;
  void record_score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale,
                         const Tensor& d_scores, const Tensor& loss_rows) override;
  void record_scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation,
                                  const Tensor& dst) override;
  uint64_t buffer_floats(uint32_t buffer) const override { return buffers_.at(buffer).size(); }
  std::vector<double> op_milliseconds(PlanId plan) const override { return op_ms_.at(plan); }

 private:
  // c (m x n, row stride ldc) = op(a) op(b), op a transpose where asked, over k: by the system's
  // BLAS where it takes the product, else by Eigen (the reference). With `a` untransposed (its
  // rows a clip's or a batch's), in calls that keep each row's sums independent of the rows
  // beside it (cpu_backend.cpp says how); a transposed `a` (weight gradients) in one call.
  void product(const float* a, uint32_t lda, bool trans_a, const float* b, uint32_t ldb, bool trans_b, float* c,
               uint32_t ldc, uint32_t m, uint32_t n, uint32_t k) const;
  // Whether the system's BLAS takes a product of this n and k (else Eigen does).
  bool takes_blas(bool trans_a, uint32_t n, uint32_t k) const;
  // The fewest rows `product` computes an untransposed product of this n and k with (it pads
  // fewer), and the multiple Eigen's calls are made of: a row block smaller is work wasted.
  uint32_t product_rows(uint32_t n, uint32_t k) const;
  // 64-byte aligned: Eigen's small products peel elements until aligned, so an unaligned base
  // would make results depend on where the allocator put each buffer.
  using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;
  std::vector<AlignedFloats> buffers_;
  std::vector<std::function<void()>> recording_;
  std::vector<std::vector<std::function<void()>>> plans_;
  std::vector<std::vector<double>> op_ms_;  // by plan: each op's time in the last replay, if profiled
  std::unique_ptr<ThreadPool> pool_;
  const Blas* blas_;  // the system's BLAS for the products (nn/blas.h), or null: Eigen's
};

}  // namespace emovae::nn
