#include "host/nn/backend.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

#include "compute/context.h"
#include "host/nn/cpu_backend.h"
#include "host/nn/vulkan_backend.h"

namespace emovae::nn {
namespace {

[[noreturn]] void fail(const char* op, const std::string& what) {
  throw std::invalid_argument(std::string(op) + ": " + what);
}

std::string both(const Tensor& a, const Tensor& b) { return a.shape() + " and " + b.shape(); }

void same_shape(const char* op, const char* a_name, const Tensor& a, const char* b_name, const Tensor& b) {
  if (a.groups != b.groups || a.rows != b.rows || a.cols != b.cols)
    fail(op, std::string(a_name) + " and " + b_name + " must have one shape, got " + both(a, b));
}

void needs_aligned(const char* op, const char* name, const Tensor& t) {
  if (t.offset % 4 || t.ld % 4 || (t.groups > 1 && t.group_stride % 4))
    fail(op, std::string(name) + " must start on a multiple of 4 floats with rows a multiple of 4 apart");
}

}  // namespace

void Backend::validate(const char* op, const char* name, const Tensor& t) const {
  if (!t.valid() || t.buffer >= buffer_count()) fail(op, std::string(name) + " is not an allocated tensor");
  if (t.buffer < freed_buffers_.size() && freed_buffers_[t.buffer])
    fail(op, std::string(name) + " (" + t.shape() + ") was freed");
  if (t.cols > t.ld && t.rows > 1) fail(op, std::string(name) + " has more columns than its row stride");
  if (t.offset + t.span() > buffer_floats(t.buffer))
    fail(op, std::string(name) + " (" + t.shape() + " at offset " + std::to_string(t.offset) +
                 ") reaches past the end of its buffer of " + std::to_string(buffer_floats(t.buffer)) + " floats");
}

void Backend::check_tensor(const char* op, const char* name, const Tensor& t) {
  validate(op, name, t);
  recording_buffers_.push_back(t.buffer);
}

void Backend::check_plan(const char* op, PlanId plan) const {
  if (plan >= plan_buffers_.size()) fail(op, "plan " + std::to_string(plan) + " was never recorded");
  if (freed_plans_[plan]) fail(op, "plan " + std::to_string(plan) + " was freed");
}

void Backend::submit(PlanId plan) {
  check_plan("submit", plan);
  submit_plan(plan);
}

void Backend::wait(PlanId plan) {
  check_plan("wait", plan);
  wait_plan(plan);
}

PlanStats Backend::stats(PlanId plan) const {
  check_plan("stats", plan);
  return plan_stats(plan);
}

void Backend::free(const Tensor& t) {
  validate("free", "tensor", t);
  if (recording_) throw std::logic_error("free: a plan is being recorded");
  for (size_t plan = 0; plan < plan_buffers_.size(); ++plan)
    if (!freed_plans_[plan] && std::binary_search(plan_buffers_[plan].begin(), plan_buffers_[plan].end(), t.buffer))
      fail("free", "the " + t.shape() + " tensor is used by plan " + std::to_string(plan) + "; free the plan first");
  release_buffer(t.buffer);
  if (freed_buffers_.size() <= t.buffer) freed_buffers_.resize(t.buffer + 1, false);
  freed_buffers_[t.buffer] = true;
}

void Backend::free(PlanId plan) {
  check_plan("free", plan);
  release_plan(plan);
  freed_plans_[plan] = true;
  plan_buffers_[plan] = {};
  plan_labels_[plan] = {};
}

size_t Backend::live_tensors() const {
  return buffer_count() - size_t(std::count(freed_buffers_.begin(), freed_buffers_.end(), true));
}

void Backend::write(const Tensor& t, std::span<const float> dense) {
  validate("write", "tensor", t);
  if (dense.size() != t.elements())
    fail("write", "a " + t.shape() + " tensor takes " + std::to_string(t.elements()) + " values, got " +
                      std::to_string(dense.size()));
  write_dense(t, dense);
}

std::vector<float> Backend::read(const Tensor& t) {
  validate("read", "tensor", t);
  return read_dense(t);
}

void Backend::write_control(const Tensor& control, const StepControl& c) {
  validate("write_control", "control", control);
  if (control.elements() != kControlFloats) fail("write_control", "the control tensor must hold 8 floats");
  uint32_t words[kControlFloats] = {uint32_t(c.seed), uint32_t(c.seed >> 32), uint32_t(c.step),
                                    uint32_t(c.step >> 32), std::bit_cast<uint32_t>(c.learning_rate),
                                    std::bit_cast<uint32_t>(c.adam_correction1),
                                    std::bit_cast<uint32_t>(c.adam_correction2), 0};
  float values[kControlFloats];
  std::memcpy(values, words, sizeof(words));
  write_dense(control, values);
}

void Backend::begin_plan() {
  if (recording_) throw std::logic_error("begin_plan: a plan is already being recorded");
  recording_ = true;
  labels_.clear();
  recording_buffers_.clear();
  begin_recording();
}

PlanId Backend::end_plan() {
  if (!recording_) throw std::logic_error("end_plan: no plan is being recorded");
  recording_ = false;
  PlanId plan = end_recording();
  if (plan_labels_.size() <= plan) {
    plan_labels_.resize(plan + 1);
    plan_buffers_.resize(plan + 1);
    freed_plans_.resize(plan + 1, false);
  }
  plan_labels_[plan] = std::move(labels_);
  labels_.clear();
  std::sort(recording_buffers_.begin(), recording_buffers_.end());
  recording_buffers_.erase(std::unique(recording_buffers_.begin(), recording_buffers_.end()), recording_buffers_.end());
  plan_buffers_[plan] = std::move(recording_buffers_);
  recording_buffers_.clear();
  return plan;
}

std::vector<OpTime> Backend::profile(PlanId plan) const {
  check_plan("profile", plan);
  std::vector<double> ms = op_milliseconds(plan);
  const std::vector<std::string>& labels = plan_labels_.at(plan);
  if (ms.size() != labels.size()) return {};  // not profiled (see set_profiling)
  std::vector<OpTime> ops;
  for (size_t i = 0; i < ms.size(); ++i) ops.push_back({labels[i], ms[i]});
  return ops;
}

#define EMOVAE_NEEDS_PLAN(op) \
  if (!recording_) throw std::logic_error(std::string(op) + ": ops are recorded into a plan; call begin_plan first")

void Backend::linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) {
  const char* op = "linear";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"w", &w}, {"b", &b}, {"y", &y}}) {
    check_tensor(op, name, *t);
    needs_aligned(op, name, *t);
  }
  if (x.groups != w.groups || y.groups != w.groups || b.groups != w.groups)
    fail(op, "x, w, b and y must have one group count");
  if (x.cols != w.cols) fail(op, "x columns must equal w columns (inputs), got x " + both(x, w));
  if (y.rows != x.rows || y.cols != w.rows)
    fail(op, "y must be " + std::to_string(x.rows) + "x" + std::to_string(w.rows) + ", got " + y.shape());
  if (b.rows != 1 || b.cols != w.rows) fail(op, "b must be 1x" + std::to_string(w.rows) + ", got " + b.shape());
  labels_.push_back(std::string(op) + " " + y.shape());
  record_linear(x, w, b, y, act);
}

void Backend::linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx, const Tensor* relu_output) {
  const char* op = "linear_backward_input";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"dy", &dy}, {"w", &w}, {"dx", &dx}}) {
    check_tensor(op, name, *t);
    needs_aligned(op, name, *t);
  }
  if (dy.groups != w.groups || dx.groups != w.groups) fail(op, "dy, w and dx must have one group count");
  if (dy.cols != w.rows) fail(op, "dy columns must equal w rows (outputs), got dy " + both(dy, w));
  if (dx.rows != dy.rows || dx.cols != w.cols)
    fail(op, "dx must be " + std::to_string(dy.rows) + "x" + std::to_string(w.cols) + ", got " + dx.shape());
  if (relu_output) {
    check_tensor(op, "relu_output", *relu_output);
    needs_aligned(op, "relu_output", *relu_output);
    same_shape(op, "relu_output", *relu_output, "dx", dx);
  }
  labels_.push_back(std::string(op) + " " + dx.shape());
  record_linear_backward_input(dy, w, dx, relu_output);
}

void Backend::linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw, const Tensor& db) {
  const char* op = "linear_backward_params";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"dy", &dy}, {"x", &x}, {"dw", &dw}, {"db", &db}}) {
    check_tensor(op, name, *t);
    needs_aligned(op, name, *t);
  }
  if (dy.groups != x.groups || dw.groups != x.groups || db.groups != x.groups)
    fail(op, "dy, x, dw and db must have one group count");
  if (dy.rows != x.rows) fail(op, "dy and x must have one row count (the batch), got " + both(dy, x));
  if (dw.rows != dy.cols || dw.cols != x.cols)
    fail(op, "dw must be " + std::to_string(dy.cols) + "x" + std::to_string(x.cols) + ", got " + dw.shape());
  if (db.rows != 1 || db.cols != dy.cols) fail(op, "db must be 1x" + std::to_string(dy.cols) + ", got " + db.shape());
  labels_.push_back(std::string(op) + " " + dw.shape());
  record_linear_backward_params(dy, x, dw, db);
}

void Backend::onehot(const Tensor& labels, const Tensor& dst) {
  const char* op = "onehot";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "labels", labels);
  check_tensor(op, "dst", dst);
  if (labels.groups != 1 || dst.groups != 1) fail(op, "labels and dst must be single matrices");
  if (labels.cols != 1 || labels.rows != dst.rows)
    fail(op, "labels must be " + std::to_string(dst.rows) + "x1, got " + labels.shape());
  labels_.push_back(std::string(op) + " " + dst.shape());
  record_onehot(labels, dst);
}

void Backend::reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream, const Tensor& eps,
                             const Tensor& z, const Tensor& kl_rows) {
  const char* op = "reparameterize";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"stats", &stats}, {"control", &control}, {"eps", &eps}, {"z", &z},
                         {"kl_rows", &kl_rows}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  }
  if (control.elements() != kControlFloats) fail(op, "control must hold 8 floats");
  if (stats.cols % 2) fail(op, "stats must hold [mu | logvar], an even column count, got " + stats.shape());
  const uint32_t latent = stats.cols / 2;
  if (eps.rows != stats.rows || eps.cols != latent)
    fail(op, "eps must be " + std::to_string(stats.rows) + "x" + std::to_string(latent) + ", got " + eps.shape());
  same_shape(op, "z", z, "eps", eps);
  if (kl_rows.rows != stats.rows || kl_rows.cols != 1)
    fail(op, "kl_rows must be " + std::to_string(stats.rows) + "x1, got " + kl_rows.shape());
  labels_.push_back(std::string(op) + " " + z.shape());
  record_reparameterize(stats, control, stream, eps, z, kl_rows);
}

void Backend::reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz, float kl_scale,
                                      const Tensor& dstats) {
  const char* op = "reparameterize_backward";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"stats", &stats}, {"eps", &eps}, {"dz", &dz}, {"dstats", &dstats}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  }
  if (stats.cols % 2 || eps.rows != stats.rows || eps.cols != stats.cols / 2)
    fail(op, "eps must have stats' rows and half its columns, got stats " + both(stats, eps));
  same_shape(op, "dz", dz, "eps", eps);
  same_shape(op, "dstats", dstats, "stats", stats);
  labels_.push_back(std::string(op) + " " + dstats.shape());
  record_reparameterize_backward(stats, eps, dz, kl_scale, dstats);
}

void Backend::adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) {
  const char* op = "adain";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"y", &y}, {"out", &out}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1 || t->rows == 0) fail(op, std::string(name) + " must be a single non-empty matrix");
  }
  if (x.cols != y.cols) fail(op, "x and y must have one column count (latent size), got " + both(x, y));
  same_shape(op, "out", out, "x", x);
  if (!(alpha >= 0 && alpha <= 1)) fail(op, "alpha must lie in [0, 1], got " + std::to_string(alpha));
  labels_.push_back(std::string(op) + " " + out.shape());
  record_adain(x, y, alpha, eps, out);
}

void Backend::adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& dout,
                             const Tensor& dx, const Tensor& dy) {
  const char* op = "adain_backward";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"y", &y}, {"dout", &dout}, {"dx", &dx}, {"dy", &dy}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1 || t->rows == 0) fail(op, std::string(name) + " must be a single non-empty matrix");
  }
  if (x.cols != y.cols) fail(op, "x and y must have one column count (latent size), got " + both(x, y));
  same_shape(op, "dout", dout, "x", x);
  same_shape(op, "dx", dx, "x", x);
  same_shape(op, "dy", dy, "y", y);
  labels_.push_back(std::string(op) + " " + dx.shape());
  record_adain_backward(x, y, alpha, eps, dout, dx, dy);
}

void Backend::mse(const Tensor& y, const Tensor& target, float grad_scale, bool through_tanh, const Tensor& dy,
                  const Tensor& sq_rows) {
  const char* op = "mse";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"y", &y}, {"target", &target}, {"dy", &dy}, {"sq_rows", &sq_rows}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  }
  if (target.cols != y.cols || target.rows == 0)
    fail(op, "target must have y's columns and at least one row, got y " + both(y, target));
  same_shape(op, "dy", dy, "y", y);
  if (sq_rows.rows != y.rows || sq_rows.cols != 1)
    fail(op, "sq_rows must be " + std::to_string(y.rows) + "x1, got " + sq_rows.shape());
  labels_.push_back(std::string(op) + " " + dy.shape());
  record_mse(y, target, grad_scale, through_tanh, dy, sq_rows);
}

void Backend::segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) {
  const char* op = "segment_sums";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "values", values);
  check_tensor(op, "out", out);
  if (values.groups != 1 || values.cols != 1 || out.groups != 1 || out.cols != 1)
    fail(op, "values and out must be column vectors");
  if (segment == 0 || values.rows != uint64_t(segment) * out.rows)
    fail(op, "values must hold out.rows segments of " + std::to_string(segment) + ", got " + both(values, out));
  labels_.push_back(std::string(op) + " " + out.shape());
  record_segment_sums(values, segment, scale, out);
}

void Backend::adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                   const Tensor& control, const AdamConfig& config) {
  const char* op = "adam";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"params", &params}, {"grads", &grads}, {"m", &m}, {"v", &v}, {"control", &control}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1 || t->rows != 1) fail(op, std::string(name) + " must be a flat 1xP tensor");
  }
  same_shape(op, "grads", grads, "params", params);
  same_shape(op, "m", m, "params", params);
  same_shape(op, "v", v, "params", params);
  if (control.elements() != kControlFloats) fail(op, "control must hold 8 floats");
  labels_.push_back(std::string(op) + " " + params.shape());
  record_adam(params, grads, m, v, control, config);
}

std::unique_ptr<Backend> make_backend(const BackendOptions& options) {
  if (options.kind == "auto") {
    // A GPU runs the Vulkan kernels; where Vulkan offers only a CPU device (lavapipe), Eigen on
    // the same cores is faster, and it is the reference anyway.
    bool gpu = false;
    try {
      for (const auto& d : compute::Context::list_devices()) gpu |= !d.is_cpu;
    } catch (const std::exception&) {
    }
    BackendOptions chosen = options;
    chosen.kind = gpu || !options.device.empty() ? "vulkan" : "cpu";
    return make_backend(chosen);
  }
  if (options.kind == "cpu") return std::make_unique<CpuBackend>(options.threads);
  if (options.kind == "vulkan") return std::make_unique<VulkanBackend>(options.device, options.validation);
  throw std::invalid_argument("unknown backend '" + options.kind + "': expected vulkan, cpu or auto");
}

}  // namespace emovae::nn
