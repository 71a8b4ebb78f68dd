#include "host/nn/vulkan_backend.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace emovae::nn {
namespace {

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }
uint32_t ceil_div(uint64_t a, uint64_t b) { return static_cast<uint32_t>((a + b - 1) / b); }

// Register-block size for one side of C: the smallest of 4, 8, 16 that covers short sides.
uint32_t block_for(uint32_t extent, uint32_t largest) {
  uint32_t block = 4;
  while (block < largest && block < extent) block *= 2;
  return block;
}

constexpr uint32_t kElementwiseGroup = 64;

}  // namespace

VulkanBackend::VulkanBackend(const std::string& device, bool validation, GemmKernel gemm)
    : context_(std::make_unique<compute::Context>(compute::ContextOptions{device, validation})),
      shared_tiles_(gemm == GemmKernel::SharedTiles || (gemm == GemmKernel::ByDevice && !context_->info().is_cpu)) {}

VulkanBackend::~VulkanBackend() {
  for (auto& plan : plans_)
    if (plan) plan->wait();
}

std::string VulkanBackend::describe() const {
  const auto& info = context_->info();
  return "vulkan (device " + std::to_string(info.index) + ": " + info.name + ", " + info.type + ", driver " +
         info.driver + (shared_tiles_ ? ", GEMM in shared-memory tiles" : ", GEMM in register blocks") +
         (context_->validation_enabled() ? ", validation on" : "") + ")";
}

Tensor VulkanBackend::alloc(uint32_t groups, uint32_t rows, uint32_t cols, bool stream) {
  Tensor t;
  t.buffer = static_cast<uint32_t>(buffers_.size());
  t.groups = groups;
  t.rows = rows;
  t.cols = cols;
  t.ld = padded_ld(cols);
  t.group_stride = rows * t.ld;
  uint64_t floats = uint64_t(groups) * t.group_stride;
  buffers_.push_back(std::make_unique<compute::Buffer>(
      *context_, floats * 4, stream ? compute::MemoryKind::Stream : compute::MemoryKind::Device));
  if (!buffers_.back()->mapped()) {
    std::vector<std::byte> zeros(buffers_.back()->bytes());
    buffers_.back()->write(0, zeros);
  }
  return t;
}

void VulkanBackend::write_dense(const Tensor& t, std::span<const float> dense) {
  compute::Buffer& buffer = *buffers_.at(t.buffer);
  if (auto* mapped = static_cast<float*>(buffer.mapped())) {  // rows straight into the mapping
    for (uint32_t g = 0; g < t.groups; ++g)
      for (uint32_t r = 0; r < t.rows; ++r)
        std::memcpy(mapped + t.offset + uint64_t(g) * t.group_stride + uint64_t(r) * t.ld,
                    dense.data() + (uint64_t(g) * t.rows + r) * t.cols, t.cols * sizeof(float));
    return;
  }
  // Through staging: read the span first, so what lies between the rows stays as it is.
  const uint64_t first = t.offset, count = t.span();
  std::vector<float> staged(count);
  buffer.read(first * 4, std::as_writable_bytes(std::span(staged)));
  size_t i = 0;
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) staged[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c] = dense[i++];
  buffer.write(first * 4, std::as_bytes(std::span(staged)));
}

std::vector<float> VulkanBackend::read_dense(const Tensor& t) {
  std::vector<float> staged(t.span());
  buffers_.at(t.buffer)->read(uint64_t(t.offset) * 4, std::as_writable_bytes(std::span(staged)));
  std::vector<float> out;
  out.reserve(t.elements());
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) out.push_back(staged[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c]);
  return out;
}

void VulkanBackend::begin_recording() { recording_ = std::make_unique<compute::Stream>(*context_, profiling()); }

PlanId VulkanBackend::end_recording() {
  recording_->finish();
  plans_.push_back(std::move(recording_));
  return static_cast<PlanId>(plans_.size() - 1);
}

void VulkanBackend::submit_plan(PlanId plan) { plans_.at(plan)->submit(); }
void VulkanBackend::wait_plan(PlanId plan) { plans_.at(plan)->wait(); }

void VulkanBackend::release_plan(PlanId plan) {
  plans_.at(plan)->wait();
  plans_.at(plan).reset();
}

PlanStats VulkanBackend::plan_stats(PlanId plan) const {
  const auto& stream = *plans_.at(plan);
  return {stream.dispatch_count(), stream.barrier_count(), stream.last_milliseconds()};
}

std::vector<double> VulkanBackend::op_milliseconds(PlanId plan) const {
  return plans_.at(plan)->dispatch_milliseconds();
}

const compute::Kernel& VulkanBackend::kernel(const compute::KernelSpec& spec) {
  std::string key = spec.name;
  for (uint32_t v : spec.specialization) {
    key += ':';
    key += std::to_string(v);
  }
  auto it = kernels_.find(key);
  if (it == kernels_.end()) it = kernels_.emplace(key, std::make_unique<compute::Kernel>(*context_, spec)).first;
  return *it->second;
}

void VulkanBackend::dispatch(const compute::KernelSpec& spec, std::vector<Operand> operands,
                             std::vector<uint32_t> push, uint32_t gx, uint32_t gy, uint32_t gz) {
  compute::Dispatch d;
  d.kernel = &kernel(spec);
  for (const Operand& o : operands) {
    d.bindings.push_back(buffers_.at(o.tensor->buffer).get());
    d.accesses.push_back({d.bindings.back(), uint64_t(o.tensor->offset) * 4, o.tensor->span() * 4, o.write});
  }
  d.push = std::move(push);
  d.groups[0] = gx;
  d.groups[1] = gy;
  d.groups[2] = gz;
  recording_->record(d);
}

// C (m x n per group) = sum over k of A(i, r) B(r, j), through gemm.comp. Unused bindings are
// bound to C without an access, so they cause no barrier.
void VulkanBackend::gemm(GemmOperand a, GemmOperand b, const Tensor& c, uint32_t m, uint32_t n, uint32_t k,
                         uint32_t mode, const Tensor* bias, const Tensor* aux, const Tensor* bias_grad) {
  // Register blocks: 16x16 outputs per invocation (smaller for small matrices), 16 invocations
  // along the rows per workgroup, one column block per workgroup (see lavapipe-notes). Shared
  // tiles: 64x64 outputs per workgroup of 16x16 invocations.
  const uint32_t tile = shared_tiles_ ? 64 : block_for(std::min(m, n), 16);
  const uint32_t lx = 16;
  compute::KernelSpec spec{shared_tiles_ ? "gemm_shared" : "gemm_t" + std::to_string(tile),
                           {compute::Binding::Texel, compute::Binding::Texel, compute::Binding::Image,
                            compute::Binding::Texel, compute::Binding::Texel, compute::Binding::Storage},
                           17 * 4,
                           {lx, a.along_r ? 1u : 0u, b.along_r ? 1u : 0u, mode}};
  compute::Dispatch d;
  d.kernel = &kernel(spec);
  auto buffer_of = [&](const Tensor* t) { return buffers_.at((t ? t : &c)->buffer).get(); };
  d.bindings = {buffer_of(&a.t), buffer_of(&b.t), buffer_of(&c), buffer_of(bias), buffer_of(aux), buffer_of(bias_grad)};
  auto access = [&](const Tensor& t, bool write) {
    d.accesses.push_back({buffers_.at(t.buffer).get(), uint64_t(t.offset) * 4, t.span() * 4, write});
  };
  access(a.t, false);
  access(b.t, false);
  access(c, true);
  if (bias) access(*bias, false);
  if (bias_grad) access(*bias_grad, true);
  if (aux) access(*aux, false);
  const Tensor* bias_tensor = bias_grad ? bias_grad : bias;
  d.push = {m, n, k,
            a.t.offset, a.t.ld, a.t.group_stride,
            b.t.offset, b.t.ld, b.t.group_stride,
            c.offset, c.ld, c.group_stride,
            bias_tensor ? bias_tensor->offset : 0u, bias_tensor ? bias_tensor->group_stride : 0u,
            aux ? aux->offset : 0u, aux ? aux->ld : 0u, aux ? aux->group_stride : 0u};
  d.groups[0] = shared_tiles_ ? ceil_div(m, tile) : ceil_div(ceil_div(m, tile), lx);
  d.groups[1] = ceil_div(n, tile);
  d.groups[2] = c.groups;
  recording_->record(d);
}

void VulkanBackend::record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) {
  gemm({x, true}, {w, true}, y, x.rows, w.rows, x.cols, static_cast<uint32_t>(act), &b, nullptr, nullptr);
}

void VulkanBackend::record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                                 const Tensor* relu_output) {
  gemm({dy, true}, {w, false}, dx, dy.rows, w.cols, w.rows, relu_output ? 4u : 0u, nullptr, relu_output, nullptr);
}

void VulkanBackend::record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw,
                                                  const Tensor& db) {
  gemm({dy, false}, {x, false}, dw, dy.cols, x.cols, x.rows, 5u, nullptr, nullptr, &db);
}

void VulkanBackend::record_onehot(const Tensor& labels, const Tensor& dst) {
  dispatch({"onehot", {compute::Binding::Storage, compute::Binding::Storage}, 6 * 4, {kElementwiseGroup}},
           {{&labels, false}, {&dst, true}}, {labels.offset, labels.ld, dst.offset, dst.ld, dst.rows, dst.cols},
           ceil_div(dst.rows, kElementwiseGroup));
}

void VulkanBackend::record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream,
                                          const Tensor& eps, const Tensor& z, const Tensor& kl_rows) {
  using compute::Binding;
  dispatch({"reparameterize", std::vector<Binding>(5, Binding::Storage), 12 * 4, {kElementwiseGroup}},
           {{&stats, false}, {&control, false}, {&eps, true}, {&z, true}, {&kl_rows, true}},
           {stats.offset, stats.ld, control.offset, eps.offset, eps.ld, z.offset, z.ld, kl_rows.offset, kl_rows.ld,
            stats.rows, eps.cols, stream},
           ceil_div(stats.rows, kElementwiseGroup));
}

void VulkanBackend::record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz,
                                                   float kl_scale, const Tensor& dstats) {
  using compute::Binding;
  dispatch({"reparameterize_backward", std::vector<Binding>(4, Binding::Storage), 11 * 4, {kElementwiseGroup}},
           {{&stats, false}, {&eps, false}, {&dz, false}, {&dstats, true}},
           {stats.offset, stats.ld, eps.offset, eps.ld, dz.offset, dz.ld, dstats.offset, dstats.ld, stats.rows,
            eps.cols, bits(kl_scale)},
           ceil_div(stats.rows, kElementwiseGroup));
}

void VulkanBackend::record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) {
  using compute::Binding;
  dispatch({"adain", std::vector<Binding>(3, Binding::Storage), 11 * 4, {kElementwiseGroup}},
           {{&x, false}, {&y, false}, {&out, true}},
           {x.offset, x.ld, x.rows, y.offset, y.ld, y.rows, out.offset, out.ld, x.cols, bits(alpha), bits(eps)},
           ceil_div(x.cols, kElementwiseGroup));
}

void VulkanBackend::record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps,
                                          const Tensor& dout, const Tensor& dx, const Tensor& dy) {
  using compute::Binding;
  dispatch({"adain_backward", std::vector<Binding>(5, Binding::Storage), 15 * 4, {kElementwiseGroup}},
           {{&x, false}, {&y, false}, {&dout, false}, {&dx, true}, {&dy, true}},
           {x.offset, x.ld, x.rows, y.offset, y.ld, y.rows, dout.offset, dout.ld, dx.offset, dx.ld, dy.offset,
            dy.ld, x.cols, bits(alpha), bits(eps)},
           ceil_div(x.cols, kElementwiseGroup));
}

void VulkanBackend::record_mse(const Tensor& y, const Tensor& target, float grad_scale, bool through_tanh,
                               const Tensor& dy, const Tensor& sq_rows) {
  using compute::Binding;
  dispatch({"mse", std::vector<Binding>(4, Binding::Storage), 13 * 4, {kElementwiseGroup}},
           {{&y, false}, {&target, false}, {&dy, true}, {&sq_rows, true}},
           {y.offset, y.ld, target.offset, target.ld, target.rows, dy.offset, dy.ld, sq_rows.offset, sq_rows.ld,
            y.rows, y.cols, bits(grad_scale), through_tanh ? 1u : 0u},
           ceil_div(y.rows, kElementwiseGroup));
}

void VulkanBackend::record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) {
  using compute::Binding;
  dispatch({"segment_sums", std::vector<Binding>(2, Binding::Storage), 7 * 4, {kElementwiseGroup}},
           {{&values, false}, {&out, true}},
           {values.offset, values.ld, out.offset, out.ld, out.rows, segment, bits(scale)},
           ceil_div(out.rows, kElementwiseGroup));
}

void VulkanBackend::record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                                const Tensor& control, const AdamConfig& config) {
  using compute::Binding;
  for (const Tensor* t : {&params, &grads, &m, &v})
    if (t->offset % 4) throw std::invalid_argument("adam: flat tensors must start on a multiple of 4 floats");
  dispatch({"adam",
            {Binding::Texel, Binding::Texel, Binding::Texel, Binding::Texel, Binding::Image, Binding::Image,
             Binding::Image, Binding::Storage},
            9 * 4,
            {kElementwiseGroup}},
           {{&params, false}, {&grads, false}, {&m, false}, {&v, false}, {&params, true}, {&m, true}, {&v, true},
            {&control, false}},
           {params.offset, grads.offset, m.offset, v.offset, control.offset, params.cols, bits(config.beta1),
            bits(config.beta2), bits(config.epsilon)},
           ceil_div(ceil_div(params.cols, 4), kElementwiseGroup));
}

}  // namespace emovae::nn
