#pragma once
// The op set of the model behind one interface, implemented twice: CpuBackend (Eigen, the
// reference) and VulkanBackend (the kernels in shaders/). Ops are not executed when called:
// they are recorded into the open plan, which is then replayed as often as needed with only
// the contents of input tensors changing. The public methods check shapes (once, here, for both
// backends) and then record through the protected virtuals.
//
// Host access. A tensor is allocated for one of three kinds of host access (HostAccess):
// set-up tensors are written and read at once, outside plans (immediate, but slow where the
// host cannot map device memory); per-step inputs are written by the host before each replay
// and moved to the device by an upload op recorded at the top of the plan; results are written
// by kernels into memory the host reads after waiting for the plan. A plan must not run while
// the host writes or reads tensors it uses (wait for it first).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/nn/tensor.h"

namespace emovae::nn {

// LeakyRelu: max(x, kLeakyReluSlope x), the slope of the temporal model's convolutions (the
// slope GenMoStyle and the pilot of docs/emotion-measurements use).
enum class Activation { None, Relu, Tanh, LeakyRelu };
constexpr float kLeakyReluSlope = 0.2f;

// The reach of a 1-D convolution over time: output step o of a clip reads frames
// o stride - padding + j, j < size, with zeros outside the clip.
struct TimeWindow {
  uint32_t size = 1, stride = 1, padding = 0;
  // Output steps of a clip of `frames` frames; 0 where not even one window fits.
  uint32_t steps(uint32_t frames) const {
    const uint64_t reach = uint64_t(frames) + 2 * uint64_t(padding);
    return reach < size || stride == 0 ? 0 : uint32_t((reach - size) / stride + 1);
  }
};

enum class HostAccess {
  Setup,   // written and read at once (parameters, data tables, latents)
  Input,   // rewritten before replays; a plan's upload() op brings it to the device
  Result,  // written by kernels into host-readable memory (losses, generated rows)
};

// What a replayed plan reads that changes between replays; the host writes it into a control
// tensor (8 floats of bits) before each submit.
struct StepControl {
  uint64_t seed = 0;
  uint64_t step = 0;          // Philox counter: a new epsilon for every step
  float learning_rate = 0;
  float adam_correction1 = 1;  // 1 - beta1^t
  float adam_correction2 = 1;  // 1 - beta2^t
  uint32_t slot = 0;           // the row of store_in_slot's ring
};
constexpr uint32_t kControlFloats = 8;

// What score_loss makes of the score it picks (s): an adversarial critic's hinge on real clips,
// relu(1 - s), and on generated ones, relu(1 + s); the generator's term, -s.
enum class ScoreLoss { HingeReal, HingeFake, Negated };

struct AdamConfig {
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

using PlanId = uint32_t;

// One recorded op of a plan and its time in the last replay (device time on Vulkan).
struct OpTime {
  std::string label;  // the op and its output's shape, e.g. "linear 256x648"
  double ms;
};

struct PlanStats {
  size_t dispatches = 0;  // kernels launched per replay (0 on the CPU backend)
  size_t copies = 0;      // host-to-device copies per replay (0 where the device maps its memory)
  size_t barriers = 0;
  double device_ms = 0;   // timestamps around the last replay (0 where not measured)
  uint64_t upload_bytes = 0;  // what the host sends per replay: the bytes of its upload() ops
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string describe() const = 0;  // backend, device and driver

  // Memory. Tensors start zeroed. Sizes are refused, naming the limit, past 2^32 floats (32-bit
  // element indices) or what the device can hold in one buffer.
  Tensor alloc(uint32_t groups, uint32_t rows, uint32_t cols, HostAccess access = HostAccess::Setup);
  Tensor alloc(uint32_t rows, uint32_t cols, HostAccess access = HostAccess::Setup) {
    return alloc(1, rows, cols, access);
  }
  // Dense values in group, row, column order (padding skipped). An Input tensor's write reaches
  // the device at the next upload() of it; a Result tensor's read sees the last finished plan.
  void write(const Tensor& t, std::span<const float> dense);
  std::vector<float> read(const Tensor& t);
  // Row indices (gather_windows) are stored as the bits of uint32 values.
  void write_indices(const Tensor& t, std::span<const uint32_t> indices);
  void write_control(const Tensor& control, const StepControl& values);

  // Plans.
  void begin_plan();
  PlanId end_plan();
  void submit(PlanId plan);  // may return before the plan has finished
  void wait(PlanId plan);
  void run(PlanId plan) { submit(plan); wait(plan); }
  PlanStats stats(PlanId plan) const;

  // Releasing memory: free(tensor) releases the memory alloc() returned it in (with every view
  // of it); free(plan) a recorded plan. A tensor that a live plan uses cannot be freed (free
  // the plan first); a freed tensor or plan cannot be used.
  void free(const Tensor& t);
  void free(PlanId plan);
  size_t live_tensors() const;  // allocations not yet freed
  // Timing of each op: plans recorded after set_profiling(true) time every op of each replay
  // (one timestamp per dispatch on Vulkan, a clock around each op on the CPU), at some cost.
  void set_profiling(bool on) { profiling_ = on; }
  std::vector<OpTime> profile(PlanId plan) const;  // empty unless the plan was profiled

  // Recorded at the top of a plan: what the host wrote into Input tensor t reaches the device.
  void upload(const Tensor& t);
  // dst[r, w*F + c] = table[clamp(p + w - (window - 1) / 2, first, last), c] for w < window,
  // c < F = table.cols, where row r of `index` [R, 3] holds the indices p, first, last: a
  // window of rows around p that stays inside rows [first, last] (its clip). window 1 gathers
  // rows p.
  void gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst);
  // y = act(x w^T + b) per group; x [G,M,K], w [G,N,K], b [G,1,N], y [G,M,N].
  void linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act);
  // dx = dy w, then, with activation_output (what the ReLU or leaky ReLU `activation` wrote
  // into x), times that activation's slope where activation_output <= 0: 0 for ReLU,
  // kLeakyReluSlope for leaky ReLU. (A convolution's windows hold copies of the activation
  // outputs below it, so masking the windows' gradient masks each copy before they are summed.)
  void linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx, const Tensor* activation_output,
                             Activation activation = Activation::Relu);
  // dw = dy^T x, db = column sums of dy.
  void linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw, const Tensor& db);
  // dst[r, c] = (c == labels[r]): the one-hot label block beside a feature block.
  void onehot(const Tensor& labels, const Tensor& dst);
  // stats = [mu | logvar] [R, 2L]; eps[r,c] = normal_draw(seed, step, stream, r*L + c);
  // z = mu + exp(logvar/2) * eps; kl_rows[r] = -1/2 sum_c (1 + logvar - mu^2 - exp(logvar)).
  void reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream, const Tensor& eps,
                      const Tensor& z, const Tensor& kl_rows);
  // dstats = d/dstats of (z's loss, given dz) + kl_scale * sum_r kl_rows[r].
  void reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz, float kl_scale,
                               const Tensor& dstats);
  // out = (1-alpha) x + alpha (sigma_y (x - mu_x) / sigma_x + mu_y), statistics per column over
  // rows, sigma = sqrt(biased variance + eps).
  void adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out);
  // dx += d/dx, dy += d/dy of sum(dout * out).
  void adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& dout,
                      const Tensor& dx, const Tensor& dy);
  // Row r of y against row (r mod target.rows) of target, weighted by w_r = row_weights[r] (1
  // without weights): sq_rows[r] = w_r sum_c (y - t)^2, dy = w_r grad_scale 2 (y - t), times
  // (1 - y^2) when y is a tanh output (the pre-activation gradient). Sums in the fixed tree
  // order of reduce.glsl.
  void mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale, bool through_tanh,
           const Tensor& dy, const Tensor& sq_rows);
  // Softmax cross-entropy of each row of logits against its label (labels as onehot reads them):
  // loss_rows[r] = log sum_c exp(logits[r, c]) - logits[r, labels[r]] (max-shifted),
  // d_logits = grad_scale (softmax(logits[r]) - onehot(labels[r])). Sums in order of the columns.
  void cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale, const Tensor& d_logits,
                     const Tensor& loss_rows);
  // out = a + scale * b, element by element: the residual decoder's targets (scale -1), its
  // generated frames (1), a second gradient added into a first. out may be a (in place).
  void add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out);
  // out[k] = scale * sum of values[k*segment .. (k+1)*segment), in a fixed order.
  void segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out);
  // ring[s, k] = values[k] for the slot s in control word 7: each replay leaves its values in
  // the slot the host chose for it, so several replays can be in flight before it reads them.
  void store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring);
  // Adam with bias correction over flat [1, P] tensors, in place; lr and corrections from control.
  void adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v, const Tensor& control,
            const AdamConfig& config);

  // Ops over time. Their x holds clips of `frames` rows each, back to back (clip k: rows
  // [k frames, (k + 1) frames)); sums over time are taken in order of the frames on both
  // backends, and backward ops write their gradients (they do not add to them). T = frames,
  // C = x.cols below.
  //
  // A 1-D convolution over time is time_windows, then linear over the windows:
  // dst[k S + o, j C + c] = x[k T + o stride + j - padding, c] for j < size, 0 outside clip k,
  // S = window.steps(T) steps per clip.
  void time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst);
  // Its backward: dx[k T + t, c] = the sum of the entries of d_windows that time_windows copied
  // from x[k T + t, c], in order of j (a gather over the windows that hold each frame: no
  // atomics, the same sum on every run and both backends).
  void time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window, const Tensor& dx);
  // dst[r, c] = scale x[r / count, c]: nearest upsampling over time by `count` (scale 1; the
  // clips stay back to back), and the backward of a mean over `count` frames (scale 1 / count).
  void repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst);
  // dst[r, c] = scale (the sum of x[r count + i, c] over i < count, in order of i): the mean over
  // each clip's time (count = its frames, scale 1 / count), and the backward of repeat_rows.
  void sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst);
  // Instance normalisation: each clip's columns to zero mean and unit deviation over its frames,
  // dst = (x - mean) / sqrt(biased variance + eps), no affine.
  void instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst);
  // dx = the gradient through it of d_out.
  void instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps, const Tensor& dx);
  // AdaIN's modulation by a code: clip k scaled and shifted by row k of scale_shift [clips, 2C]
  // (a linear layer of its style code), dst[k T + t, c] = x (1 + scale_shift[k, c]) +
  // scale_shift[k, C + c]. With instance_norm before it, that is AdaIN.
  void clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst);
  // dx = d_out (1 + scale); d_scale_shift[k] = (sum over clip k's frames of d_out x | of d_out).
  void clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out, uint32_t frames,
                            const Tensor& dx, const Tensor& d_scale_shift);
  // dst[k T + t] = scale (x[k T + t] - x[k T + t - 1]), 0 for each clip's first frame: how fast
  // each feature changes, beside the features in a critic's input, and the smoothness term's.
  void frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst);
  // Its backward: dx[k T + t] = scale (d[k T + t] (t > 0) - d[k T + t + 1] (t + 1 < T)).
  void frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale, const Tensor& dx);
  // Row r's score of its label, s = scores[r, labels[r]] (labels as onehot reads them), through
  // `loss`: loss_rows[r] = loss(s), d_scores[r] = grad_scale loss'(s) at that column, 0 elsewhere.
  void score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale, const Tensor& d_scores,
                  const Tensor& loss_rows);
  // dst = x where activation_output > 0, else x times the slope of `activation` (ReLU 0, leaky
  // ReLU kLeakyReluSlope): the activation's derivative, element by element (a gradient of a
  // gradient goes forward through the masks the backward took).
  void scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation, const Tensor& dst);

 protected:
  // A buffer of `floats` floats (zeroed) for tensors of this access; returns its index.
  virtual uint32_t create_buffer(uint64_t floats, HostAccess access) = 0;
  virtual void write_dense(const Tensor& t, std::span<const float> dense) = 0;
  virtual std::vector<float> read_dense(const Tensor& t) = 0;
  virtual void begin_recording() = 0;
  virtual PlanId end_recording() = 0;
  virtual void submit_plan(PlanId plan) = 0;
  virtual void wait_plan(PlanId plan) = 0;
  virtual PlanStats plan_stats(PlanId plan) const = 0;
  virtual void release_buffer(uint32_t buffer) = 0;  // its memory; the index stays taken
  virtual void release_plan(PlanId plan) = 0;       // waits for it first
  virtual size_t buffer_count() const = 0;          // buffers ever allocated
  virtual void record_upload(const Tensor& t) = 0;
  virtual void record_gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst) = 0;
  virtual void record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) = 0;
  virtual void record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                            const Tensor* activation_output, Activation activation) = 0;
  virtual void record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw,
                                             const Tensor& db) = 0;
  virtual void record_onehot(const Tensor& labels, const Tensor& dst) = 0;
  virtual void record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream,
                                     const Tensor& eps, const Tensor& z, const Tensor& kl_rows) = 0;
  virtual void record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz,
                                              float kl_scale, const Tensor& dstats) = 0;
  virtual void record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) = 0;
  virtual void record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps,
                                     const Tensor& dout, const Tensor& dx, const Tensor& dy) = 0;
  virtual void record_mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale,
                          bool through_tanh, const Tensor& dy, const Tensor& sq_rows) = 0;
  virtual void record_cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale,
                                    const Tensor& d_logits, const Tensor& loss_rows) = 0;
  virtual void record_add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out) = 0;
  virtual void record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) = 0;
  virtual void record_store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring) = 0;
  virtual void record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                           const Tensor& control, const AdamConfig& config) = 0;
  virtual void record_time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst) = 0;
  virtual void record_time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window,
                                            const Tensor& dx) = 0;
  virtual void record_repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) = 0;
  virtual void record_sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) = 0;
  virtual void record_instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst) = 0;
  virtual void record_instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps,
                                             const Tensor& dx) = 0;
  virtual void record_clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst) = 0;
  virtual void record_clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out,
                                           uint32_t frames, const Tensor& dx, const Tensor& d_scale_shift) = 0;
  virtual void record_frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst) = 0;
  virtual void record_frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale,
                                                 const Tensor& dx) = 0;
  virtual void record_score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale,
                                 const Tensor& d_scores, const Tensor& loss_rows) = 0;
  virtual void record_scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation,
                                          const Tensor& dst) = 0;

  // Tensors this backend allocated: their buffer's size, to check views against it.
  virtual uint64_t buffer_floats(uint32_t buffer) const = 0;

  bool profiling() const { return profiling_; }
  // Called before each op's record_* call, in record order.
  virtual void on_op_begin() {}
  // The time of each op of the plan's last replay, in record order; empty if not profiled.
  virtual std::vector<double> op_milliseconds(PlanId plan) const = 0;

 private:
  // check_tensor: a tensor an op of the open plan uses (remembered for free()); validate: any.
  void begin_op(std::string label);
  void check_tensor(const char* op, const char* name, const Tensor& t);
  void check_access(const char* op, const char* name, const Tensor& t, HostAccess access) const;
  void validate(const char* op, const char* name, const Tensor& t) const;
  void check_plan(const char* op, PlanId plan) const;
  bool recording_ = false;
  std::vector<bool> freed_buffers_;                  // by buffer index
  std::vector<uint32_t> recording_buffers_;          // buffers the open plan uses
  std::vector<std::vector<uint32_t>> plan_buffers_;  // by plan id, sorted
  std::vector<bool> freed_plans_;                    // by plan id
  std::vector<HostAccess> access_;                   // by buffer index
  uint64_t recording_upload_bytes_ = 0;
  std::vector<uint64_t> plan_upload_bytes_;          // by plan id
  bool profiling_ = false;
  std::vector<std::string> labels_;                    // of the plan being recorded
  std::vector<std::vector<std::string>> plan_labels_;  // by plan id
};

struct BackendOptions {
  std::string kind = "auto";   // "vulkan", "cpu", or "auto" (vulkan on a GPU, else cpu)
  std::string device;          // Vulkan device index or name substring
  bool validation = false;     // Vulkan validation layers
  int threads = 0;             // CPU backend threads; 0: all cores, and never more than the machine has
};

std::unique_ptr<Backend> make_backend(const BackendOptions& options);

// A backend with the reason it was chosen ("asked for with --backend cpu", "auto: ..."), for
// commands to say which one runs and why.
struct ChosenBackend {
  std::unique_ptr<Backend> backend;
  std::string why;
};
ChosenBackend choose_backend(const BackendOptions& options);

}  // namespace emovae::nn
