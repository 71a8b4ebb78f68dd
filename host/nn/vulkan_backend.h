#pragma once
// The kernels of shaders/ through compute/: each recorded op becomes one dispatch (or a copy,
// or nothing) in the plan's command stream, with the barriers its data dependencies need.
#include <map>
#include <memory>

#include "compute/buffer.h"
#include "compute/context.h"
#include "compute/kernel.h"
#include "compute/stream.h"
#include "host/nn/backend.h"

namespace emovae::nn {

// The GEMM kernel: register blocks (CPU devices: lavapipe) or shared-memory tiles (GPUs).
enum class GemmKernel { ByDevice, RegisterBlocks, SharedTiles };

struct VulkanOptions {
  std::string device;  // index or name substring; empty: EMOVAE_DEVICE, else the best device
  bool validation = false;
  bool imitate_discrete_gpu = false;  // see compute::ContextOptions
  GemmKernel gemm = GemmKernel::ByDevice;
};

class VulkanBackend final : public Backend {
 public:
  explicit VulkanBackend(const VulkanOptions& options);
  ~VulkanBackend() override;
  std::string describe() const override;
  compute::Context& context() { return *context_; }

 protected:
  uint32_t create_buffer(uint64_t floats, HostAccess access) override;
  void write_dense(const Tensor& t, std::span<const float> dense) override;
  std::vector<float> read_dense(const Tensor& t) override;
  void begin_recording() override;
  PlanId end_recording() override;
  void submit_plan(PlanId plan) override;
  void wait_plan(PlanId plan) override;
  PlanStats plan_stats(PlanId plan) const override;
  void release_buffer(uint32_t buffer) override { buffers_.at(buffer) = {}; }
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
  uint64_t buffer_floats(uint32_t buffer) const override {
    return buffers_.at(buffer).device ? buffers_.at(buffer).device->bytes() / 4 : 0;
  }
  void on_op_begin() override;
  std::vector<double> op_milliseconds(PlanId plan) const override;

 private:
  // A tensor's memory: what kernels use, and for an Input tensor the host cannot map, the
  // staging copy that the host writes and upload() copies from.
  struct TensorMemory {
    std::unique_ptr<compute::Buffer> device, staging;
  };
  struct Plan {
    std::vector<std::unique_ptr<compute::Buffer>> scratch;  // split GEMMs' partial results (outlive the stream)
    std::unique_ptr<compute::Stream> stream;
    std::vector<size_t> op_first_command;  // by op: the index of its first command
  };
  class Dispatcher;
  struct GemmOperand {
    const Tensor& t;
    bool along_r;  // contiguous along the reduction index
  };
  enum class Epilogue : uint32_t {
    Store = 0, Bias = 1, BiasRelu = 2, BiasTanh = 3, MaskRelu = 4, BiasGrad = 5, BiasLeaky = 6, MaskLeaky = 7
  };
  const compute::Kernel& kernel(const compute::KernelSpec& spec);
  const compute::Buffer& buffer(const Tensor& t) const { return *buffers_.at(t.buffer).device; }
  void gemm(GemmOperand a, GemmOperand b, const Tensor& c, uint32_t m, uint32_t n, uint32_t k, Epilogue mode,
            const Tensor* bias, const Tensor* aux, const Tensor* bias_grad);

  std::unique_ptr<compute::Context> context_;
  bool shared_tiles_;  // the GEMM kernel
  std::vector<TensorMemory> buffers_;
  std::map<std::string, std::unique_ptr<compute::Kernel>> kernels_;
  std::vector<Plan> plans_;
  Plan recording_;
};

}  // namespace emovae::nn
