#pragma once
// The kernels of shaders/ through compute/: each recorded op becomes one dispatch (or none)
// in the plan's command stream, with the barriers its data dependencies need.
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

class VulkanBackend final : public Backend {
 public:
  VulkanBackend(const std::string& device, bool validation, GemmKernel gemm = GemmKernel::ByDevice);
  ~VulkanBackend() override;
  std::string describe() const override;
  Tensor alloc(uint32_t groups, uint32_t rows, uint32_t cols, bool stream = false) override;
  using Backend::alloc;
  compute::Context& context() { return *context_; }

 protected:
  void write_dense(const Tensor& t, std::span<const float> dense) override;
  std::vector<float> read_dense(const Tensor& t) override;
  void begin_recording() override;
  PlanId end_recording() override;
  void submit_plan(PlanId plan) override;
  void wait_plan(PlanId plan) override;
  PlanStats plan_stats(PlanId plan) const override;
  void release_buffer(uint32_t buffer) override { buffers_.at(buffer).reset(); }
  void release_plan(PlanId plan) override;
  size_t buffer_count() const override { return buffers_.size(); }
  void record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) override;
  void record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                    const Tensor* relu_output) override;
  void record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw, const Tensor& db) override;
  void record_onehot(const Tensor& labels, const Tensor& dst) override;
  void record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream, const Tensor& eps,
                             const Tensor& z, const Tensor& kl_rows) override;
  void record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz, float kl_scale,
                                      const Tensor& dstats) override;
  void record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) override;
  void record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& dout,
                             const Tensor& dx, const Tensor& dy) override;
  void record_mse(const Tensor& y, const Tensor& target, float grad_scale, bool through_tanh, const Tensor& dy,
                  const Tensor& sq_rows) override;
  void record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) override;
  void record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                   const Tensor& control, const AdamConfig& config) override;
  uint64_t buffer_floats(uint32_t buffer) const override {
    return buffers_.at(buffer) ? buffers_.at(buffer)->bytes() / 4 : 0;
  }
  std::vector<double> op_milliseconds(PlanId plan) const override;  // one dispatch per op

 private:
  struct Operand {
    const Tensor* tensor;
    bool write;
  };
  struct GemmOperand {
    const Tensor& t;
    bool along_r;  // contiguous along the reduction index
  };
  const compute::Kernel& kernel(const compute::KernelSpec& spec);
  void dispatch(const compute::KernelSpec& spec, std::vector<Operand> operands, std::vector<uint32_t> push,
                uint32_t groups_x, uint32_t groups_y = 1, uint32_t groups_z = 1);
  void gemm(GemmOperand a, GemmOperand b, const Tensor& c, uint32_t m, uint32_t n, uint32_t k, uint32_t mode,
            const Tensor* bias, const Tensor* aux, const Tensor* bias_grad);

  std::unique_ptr<compute::Context> context_;
  bool shared_tiles_;  // the GEMM kernel
  std::vector<std::unique_ptr<compute::Buffer>> buffers_;
  std::map<std::string, std::unique_ptr<compute::Kernel>> kernels_;
  std::vector<std::unique_ptr<compute::Stream>> plans_;
  std::unique_ptr<compute::Stream> recording_;
};

}  // namespace emovae::nn
