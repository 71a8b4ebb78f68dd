#include "host/nn/backend.h"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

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

void Backend::begin_op(std::string label) {
  labels_.push_back(std::move(label));
  on_op_begin();
}

void Backend::check_tensor(const char* op, const char* name, const Tensor& t) {
  validate(op, name, t);
  recording_buffers_.push_back(t.buffer);
}

void Backend::check_access(const char* op, const char* name, const Tensor& t, HostAccess access) const {
  static const char* names[] = {"a set-up", "an input", "a result"};
  if (access_.at(t.buffer) != access)
    fail(op, std::string(name) + " must be " + names[int(access)] + " tensor, got " + names[int(access_.at(t.buffer))] +
                 " tensor");
}

Tensor Backend::alloc(uint32_t groups, uint32_t rows, uint32_t cols, HostAccess access) {
  Tensor t;
  t.groups = groups;
  t.rows = rows;
  t.cols = cols;
  t.ld = padded_ld(cols);
  // In 64 bits: rows * ld and groups * rows * ld pass 2^32 for large requests.
  const uint64_t group_floats = uint64_t(rows) * t.ld, floats = uint64_t(groups) * group_floats;
  if (floats > kMaxTensorFloats)
    throw std::invalid_argument("alloc: a " + t.shape() + " tensor holds " + std::to_string(floats) +
                                " floats; tensors hold at most 2^32 - 4 (the kernels' 32-bit element indices)");
  t.group_stride = uint32_t(group_floats);
  t.buffer = create_buffer(floats, access);
  if (access_.size() <= t.buffer) access_.resize(t.buffer + 1);
  access_[t.buffer] = access;
  return t;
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
  PlanStats stats = plan_stats(plan);
  stats.upload_bytes = plan_upload_bytes_[plan];
  return stats;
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

void Backend::write_indices(const Tensor& t, std::span<const uint32_t> indices) {
  std::vector<float> bits(indices.size());
  std::memcpy(bits.data(), indices.data(), indices.size() * sizeof(uint32_t));
  write(t, bits);
}

void Backend::write_control(const Tensor& control, const StepControl& c) {
  validate("write_control", "control", control);
  if (control.elements() != kControlFloats) fail("write_control", "the control tensor must hold 8 floats");
  uint32_t words[kControlFloats] = {uint32_t(c.seed), uint32_t(c.seed >> 32), uint32_t(c.step),
                                    uint32_t(c.step >> 32), std::bit_cast<uint32_t>(c.learning_rate),
                                    std::bit_cast<uint32_t>(c.adam_correction1),
                                    std::bit_cast<uint32_t>(c.adam_correction2), c.slot};
  float values[kControlFloats];
  std::memcpy(values, words, sizeof(words));
  write_dense(control, values);
}

void Backend::begin_plan() {
  if (recording_) throw std::logic_error("begin_plan: a plan is already being recorded");
  recording_ = true;
  labels_.clear();
  recording_buffers_.clear();
  recording_upload_bytes_ = 0;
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
    plan_upload_bytes_.resize(plan + 1, 0);
  }
  plan_upload_bytes_[plan] = recording_upload_bytes_;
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

void Backend::upload(const Tensor& t) {
  const char* op = "upload";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "tensor", t);
  check_access(op, "tensor", t, HostAccess::Input);
  begin_op(std::string(op) + " " + t.shape());
  recording_upload_bytes_ += t.elements() * sizeof(float);
  record_upload(t);
}

void Backend::gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst) {
  const char* op = "gather_windows";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"table", &table}, {"index", &index}, {"dst", &dst}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  }
  needs_aligned(op, "table", table);
  if (window == 0) fail(op, "the window must hold at least one row");
  if (index.cols != 3) fail(op, "index must hold (row, first, last) per row, 3 columns, got " + index.shape());
  if (dst.rows != index.rows || uint64_t(dst.cols) != uint64_t(window) * table.cols)
    fail(op, "dst must be " + std::to_string(index.rows) + "x" + std::to_string(uint64_t(window) * table.cols) +
                 " (window x table columns), got " + dst.shape());
  begin_op(std::string(op) + " " + dst.shape());
  record_gather_windows(table, index, window, dst);
}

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
  begin_op(std::string(op) + " " + y.shape());
  record_linear(x, w, b, y, act);
}

void Backend::linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx, const Tensor* activation_output,
                                    Activation activation) {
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
  if (activation_output) {
    check_tensor(op, "activation_output", *activation_output);
    needs_aligned(op, "activation_output", *activation_output);
    same_shape(op, "activation_output", *activation_output, "dx", dx);
    if (activation != Activation::Relu && activation != Activation::LeakyRelu)
      fail(op, "an activation's output masks the gradient of a ReLU or a leaky ReLU only");
  }
  begin_op(std::string(op) + " " + dx.shape());
  record_linear_backward_input(dy, w, dx, activation_output, activation);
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
  begin_op(std::string(op) + " " + dw.shape());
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
  begin_op(std::string(op) + " " + dst.shape());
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
  begin_op(std::string(op) + " " + z.shape());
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
  begin_op(std::string(op) + " " + dstats.shape());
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
  begin_op(std::string(op) + " " + out.shape());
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
  begin_op(std::string(op) + " " + dx.shape());
  record_adain_backward(x, y, alpha, eps, dout, dx, dy);
}

void Backend::mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale,
                  bool through_tanh, const Tensor& dy, const Tensor& sq_rows) {
  const char* op = "mse";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"y", &y}, {"target", &target}, {"dy", &dy}, {"sq_rows", &sq_rows}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  }
  if (row_weights) {
    check_tensor(op, "row_weights", *row_weights);
    if (row_weights->groups != 1 || row_weights->rows != y.rows || row_weights->cols != 1)
      fail(op, "row_weights must be " + std::to_string(y.rows) + "x1, got " + row_weights->shape());
  }
  if (target.cols != y.cols || target.rows == 0)
    fail(op, "target must have y's columns and at least one row, got y " + both(y, target));
  same_shape(op, "dy", dy, "y", y);
  if (sq_rows.rows != y.rows || sq_rows.cols != 1)
    fail(op, "sq_rows must be " + std::to_string(y.rows) + "x1, got " + sq_rows.shape());
  begin_op(std::string(op) + " " + dy.shape());
  record_mse(y, target, row_weights, grad_scale, through_tanh, dy, sq_rows);
}

void Backend::cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale, const Tensor& d_logits,
                            const Tensor& loss_rows) {
  const char* op = "cross_entropy";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"logits", &logits}, {"labels", &labels}, {"d_logits", &d_logits},
                         {"loss_rows", &loss_rows}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix");
  }
  if (logits.cols == 0) fail(op, "logits must have at least one class");
  if (labels.rows != logits.rows || labels.cols != 1)
    fail(op, "labels must be " + std::to_string(logits.rows) + "x1, got " + labels.shape());
  same_shape(op, "d_logits", d_logits, "logits", logits);
  if (loss_rows.rows != logits.rows || loss_rows.cols != 1)
    fail(op, "loss_rows must be " + std::to_string(logits.rows) + "x1, got " + loss_rows.shape());
  begin_op(std::string(op) + " " + logits.shape());
  record_cross_entropy(logits, labels, grad_scale, d_logits, loss_rows);
}

void Backend::add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out) {
  const char* op = "add_scaled";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"a", &a}, {"b", &b}, {"out", &out}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix");
  }
  same_shape(op, "a", a, "b", b);
  same_shape(op, "out", out, "a", a);
  begin_op(std::string(op) + " " + out.shape());
  record_add_scaled(a, b, scale, out);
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
  begin_op(std::string(op) + " " + out.shape());
  record_segment_sums(values, segment, scale, out);
}

namespace {

// The ops over time take single matrices of whole clips.
void needs_clips(const char* op, const char* name, const Tensor& t, uint32_t frames) {
  if (t.groups != 1) fail(op, std::string(name) + " must be a single matrix (flatten groups first)");
  if (frames == 0 || t.rows % frames)
    fail(op, std::string(name) + " (" + t.shape() + ") must hold whole clips of " + std::to_string(frames) + " frames");
}

std::string dims(uint64_t rows, uint64_t cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

// `windows` as time_windows writes them from the clips of `frames` frames in `clips`.
void needs_windows(const char* op, const char* name, const Tensor& windows, const Tensor& clips, uint32_t frames,
                   TimeWindow window) {
  const uint32_t steps = window.steps(frames);
  if (window.size == 0 || window.stride == 0 || steps == 0)
    fail(op, "a window of " + std::to_string(window.size) + " frames, stride " + std::to_string(window.stride) +
                 ", padding " + std::to_string(window.padding) + " gives no step over a clip of " +
                 std::to_string(frames) + " frames");
  const uint64_t rows = uint64_t(clips.rows / frames) * steps, cols = uint64_t(window.size) * clips.cols;
  if (windows.groups != 1 || windows.rows != rows || windows.cols != cols)
    fail(op, std::string(name) + " must be " + dims(rows, cols) + " (clips x steps, window x columns), got " +
                 windows.shape());
}

void needs_scale_shift(const char* op, const Tensor& scale_shift, const Tensor& x, uint32_t frames) {
  if (scale_shift.groups != 1 || scale_shift.rows != x.rows / frames || scale_shift.cols != 2 * uint64_t(x.cols))
    fail(op, "scale_shift must be " + dims(x.rows / frames, 2 * uint64_t(x.cols)) +
                 " (a row of scales and shifts per clip), got " + scale_shift.shape());
}

}  // namespace

void Backend::time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst) {
  const char* op = "time_windows";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "x", x);
  check_tensor(op, "dst", dst);
  needs_clips(op, "x", x, frames);
  needs_windows(op, "dst", dst, x, frames, window);
  begin_op(std::string(op) + " " + dst.shape());
  record_time_windows(x, frames, window, dst);
}

void Backend::time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window, const Tensor& dx) {
  const char* op = "time_windows_backward";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "d_windows", d_windows);
  check_tensor(op, "dx", dx);
  needs_clips(op, "dx", dx, frames);
  needs_windows(op, "d_windows", d_windows, dx, frames, window);
  begin_op(std::string(op) + " " + dx.shape());
  record_time_windows_backward(d_windows, frames, window, dx);
}

void Backend::repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  const char* op = "repeat_rows";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "x", x);
  check_tensor(op, "dst", dst);
  if (x.groups != 1 || dst.groups != 1) fail(op, "x and dst must be single matrices");
  if (count == 0 || dst.rows != uint64_t(x.rows) * count || dst.cols != x.cols)
    fail(op, "dst must be " + dims(uint64_t(x.rows) * count, x.cols) + " (x's rows each " + std::to_string(count) +
                 " times), got " + dst.shape());
  begin_op(std::string(op) + " " + dst.shape());
  record_repeat_rows(x, count, scale, dst);
}

void Backend::sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  const char* op = "sum_rows";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "x", x);
  check_tensor(op, "dst", dst);
  needs_clips(op, "x", x, count);
  if (dst.groups != 1 || dst.rows != x.rows / count || dst.cols != x.cols)
    fail(op, "dst must be " + dims(x.rows / count, x.cols) + " (a row per " + std::to_string(count) +
                 " rows of x), got " + dst.shape());
  begin_op(std::string(op) + " " + dst.shape());
  record_sum_rows(x, count, scale, dst);
}

void Backend::instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst) {
  const char* op = "instance_norm";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "x", x);
  check_tensor(op, "dst", dst);
  needs_clips(op, "x", x, frames);
  same_shape(op, "dst", dst, "x", x);
  if (!(eps > 0)) fail(op, "eps must be positive, got " + std::to_string(eps));
  begin_op(std::string(op) + " " + dst.shape());
  record_instance_norm(x, frames, eps, dst);
}

void Backend::instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps,
                                     const Tensor& dx) {
  const char* op = "instance_norm_backward";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"d_out", &d_out}, {"dx", &dx}}) check_tensor(op, name, *t);
  needs_clips(op, "x", x, frames);
  same_shape(op, "d_out", d_out, "x", x);
  same_shape(op, "dx", dx, "x", x);
  if (!(eps > 0)) fail(op, "eps must be positive, got " + std::to_string(eps));
  begin_op(std::string(op) + " " + dx.shape());
  record_instance_norm_backward(x, d_out, frames, eps, dx);
}

void Backend::clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst) {
  const char* op = "clip_affine";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"scale_shift", &scale_shift}, {"dst", &dst}}) check_tensor(op, name, *t);
  needs_clips(op, "x", x, frames);
  same_shape(op, "dst", dst, "x", x);
  needs_scale_shift(op, scale_shift, x, frames);
  begin_op(std::string(op) + " " + dst.shape());
  record_clip_affine(x, scale_shift, frames, dst);
}

void Backend::clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out, uint32_t frames,
                                   const Tensor& dx, const Tensor& d_scale_shift) {
  const char* op = "clip_affine_backward";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"scale_shift", &scale_shift}, {"d_out", &d_out}, {"dx", &dx},
                         {"d_scale_shift", &d_scale_shift}})
    check_tensor(op, name, *t);
  needs_clips(op, "x", x, frames);
  same_shape(op, "d_out", d_out, "x", x);
  same_shape(op, "dx", dx, "x", x);
  needs_scale_shift(op, scale_shift, x, frames);
  same_shape(op, "d_scale_shift", d_scale_shift, "scale_shift", scale_shift);
  begin_op(std::string(op) + " " + dx.shape());
  record_clip_affine_backward(x, scale_shift, d_out, frames, dx, d_scale_shift);
}

void Backend::frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst) {
  const char* op = "frame_differences";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "x", x);
  check_tensor(op, "dst", dst);
  needs_clips(op, "x", x, frames);
  same_shape(op, "dst", dst, "x", x);
  begin_op(std::string(op) + " " + dst.shape());
  record_frame_differences(x, frames, scale, dst);
}

void Backend::frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale, const Tensor& dx) {
  const char* op = "frame_differences_backward";
  EMOVAE_NEEDS_PLAN(op);
  check_tensor(op, "d_differences", d_differences);
  check_tensor(op, "dx", dx);
  needs_clips(op, "d_differences", d_differences, frames);
  same_shape(op, "dx", dx, "d_differences", d_differences);
  begin_op(std::string(op) + " " + dx.shape());
  record_frame_differences_backward(d_differences, frames, scale, dx);
}

void Backend::score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale,
                         const Tensor& d_scores, const Tensor& loss_rows) {
  const char* op = "score_loss";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"scores", &scores}, {"labels", &labels}, {"d_scores", &d_scores},
                         {"loss_rows", &loss_rows}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix");
  }
  if (labels.rows != scores.rows || labels.cols != 1)
    fail(op, "labels must be " + std::to_string(scores.rows) + "x1, got " + labels.shape());
  same_shape(op, "d_scores", d_scores, "scores", scores);
  if (loss_rows.rows != scores.rows || loss_rows.cols != 1)
    fail(op, "loss_rows must be " + std::to_string(scores.rows) + "x1, got " + loss_rows.shape());
  begin_op(std::string(op) + " " + scores.shape());
  record_score_loss(scores, labels, loss, grad_scale, d_scores, loss_rows);
}

void Backend::scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation,
                                  const Tensor& dst) {
  const char* op = "scale_by_activation";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"x", &x}, {"activation_output", &activation_output}, {"dst", &dst}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix");
  }
  same_shape(op, "activation_output", activation_output, "x", x);
  same_shape(op, "dst", dst, "x", x);
  if (activation != Activation::Relu && activation != Activation::LeakyRelu)
    fail(op, "the slopes of a ReLU or a leaky ReLU only");
  begin_op(std::string(op) + " " + dst.shape());
  record_scale_by_activation(x, activation_output, activation, dst);
}

void Backend::store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring) {
  const char* op = "store_in_slot";
  EMOVAE_NEEDS_PLAN(op);
  for (auto [name, t] : {std::pair{"values", &values}, {"control", &control}, {"ring", &ring}}) {
    check_tensor(op, name, *t);
    if (t->groups != 1) fail(op, std::string(name) + " must be a single matrix");
  }
  if (values.cols != 1 || values.rows != ring.cols)
    fail(op, "values must be a column of " + std::to_string(ring.cols) + " (the ring's columns), got " + values.shape());
  if (control.elements() != kControlFloats) fail(op, "control must hold 8 floats");
  begin_op(std::string(op) + " " + ring.shape());
  record_store_in_slot(values, control, ring);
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
  begin_op(std::string(op) + " " + params.shape());
  record_adam(params, grads, m, v, control, config);
}

namespace {

int machine_cores() { return int(std::max(1u, std::thread::hardware_concurrency())); }

// The CPU backend's threads: all cores for 0, never more than the machine has (threads beyond
// the cores only wait for each other: 5,000 took 6 s to start for one clip).
int bounded_threads(int asked) {
  if (asked < 0) throw std::invalid_argument("--threads must be 0 (all cores) or a positive count, got " + std::to_string(asked));
  return asked == 0 ? machine_cores() : std::min(asked, machine_cores());
}

// What a bounded --threads says beside the backend's reason.
std::string threads_note(const BackendOptions& options) {
  if (options.threads <= machine_cores()) return "";
  return "; --threads " + std::to_string(options.threads) + " is more than this machine's " +
         std::to_string(machine_cores()) + " cores: " + std::to_string(machine_cores()) + " threads";
}

}  // namespace

ChosenBackend choose_backend(const BackendOptions& options) {
  bounded_threads(options.threads);  // a negative count is refused whichever backend runs
  if (options.kind == "auto") {
    // A GPU runs the Vulkan kernels; where Vulkan offers only a CPU device (lavapipe), Eigen on
    // the same cores is faster (docs/performance.md), and it is the reference anyway.
    BackendOptions chosen = options;
    std::string why;
    const char* env_device = std::getenv("EMOVAE_DEVICE");
    if (!options.device.empty() || (env_device && *env_device)) {
      chosen.kind = "vulkan";
      why = "auto: a Vulkan device was named (--device or EMOVAE_DEVICE)";
    } else {
      std::string gpu, cpu_only, failure;
      try {
        for (const auto& d : compute::Context::list_devices()) (d.is_cpu ? cpu_only : gpu) = d.name;
      } catch (const std::exception& e) {
        failure = e.what();
      }
      chosen.kind = gpu.empty() ? "cpu" : "vulkan";
      why = !gpu.empty()       ? "auto: the Vulkan device " + gpu + " is a GPU"
            : !failure.empty() ? "auto: no usable Vulkan device (" + failure + ")"
            : cpu_only.empty() ? "auto: no Vulkan device"
                               : "auto: the only Vulkan device is a CPU driver (" + cpu_only +
                                     "), which Eigen on the same cores outruns; --backend vulkan runs it anyway";
    }
    return {make_backend(chosen), why + (chosen.kind == "cpu" ? threads_note(options) : "")};
  }
  return {make_backend(options), "--backend " + options.kind + (options.kind == "cpu" ? threads_note(options) : "")};
}

std::unique_ptr<Backend> make_backend(const BackendOptions& options) {
  if (options.kind == "auto") return choose_backend(options).backend;
  if (options.kind == "cpu") return std::make_unique<CpuBackend>(bounded_threads(options.threads));
  if (options.kind == "vulkan") return std::make_unique<VulkanBackend>(VulkanOptions{options.device, options.validation});
  throw std::invalid_argument("unknown backend '" + options.kind + "': expected vulkan, cpu or auto");
}

}  // namespace emovae::nn
