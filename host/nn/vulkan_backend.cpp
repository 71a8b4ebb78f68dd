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

// Workgroups for a grid-stride loop over `invocations` items: at most the 65,535 that every
// device allows in x, each invocation looping over the items past the grid.
uint32_t grid_for(uint64_t invocations) {
  return uint32_t(std::clamp<uint64_t>((invocations + kElementwiseGroup - 1) / kElementwiseGroup, 1, 65535));
}
constexpr uint32_t kReduceGroup = 64;  // shaders/reduce.glsl's tree width

using compute::Binding;

}  // namespace

// The bindings, accesses and push constants of one dispatch, operand by operand. Storage
// buffers bind just the bytes the operand spans (from an aligned offset), so an op on a view
// never binds, or is limited by, the rest of a large tensor; the kernel is given the operand's
// offset inside its binding. A binding a kernel leaves unused in some mode is bound to one of
// the dispatch's own operands, accessed the same way: a placeholder buffer would be a shared
// write target between dispatches (synchronization validation counts every bound descriptor).
class VulkanBackend::Dispatcher {
 public:
  Dispatcher(VulkanBackend& backend, const compute::KernelSpec& spec) : backend_(backend) {
    d_.kernel = &backend.kernel(spec);
  }
  uint32_t storage(const Tensor& t, bool write) { return storage(backend_.buffer(t), t.offset, t.span(), write); }
  uint32_t texel(const Tensor& t, bool write) { return texel(backend_.buffer(t), t.offset, t.span(), write); }
  // The floats [first, first + span) of a buffer; returns `first` inside the binding.
  uint32_t storage(const compute::Buffer& buffer, uint64_t first, uint64_t span, bool write) {
    const size_t align = backend_.context_->properties().limits.minStorageBufferOffsetAlignment;
    const size_t begin = size_t(first) * 4, end = begin + size_t(span) * 4;
    const size_t base = begin / align * align;
    d_.bindings.push_back({&buffer, base, std::max<size_t>(end - base, 4)});
    d_.accesses.push_back({&buffer, begin, end - begin, write});
    return uint32_t((begin - base) / 4);
  }
  // Texel views cover the whole buffer: the offset stays the operand's own.
  uint32_t texel(const compute::Buffer& buffer, uint64_t first, uint64_t span, bool write) {
    d_.bindings.push_back({&buffer});
    d_.accesses.push_back({&buffer, size_t(first) * 4, size_t(span) * 4, write});
    return uint32_t(first);
  }
  void record(std::vector<uint32_t> push, uint32_t gx, uint32_t gy = 1, uint32_t gz = 1) {
    d_.push = std::move(push);
    d_.groups[0] = gx;
    d_.groups[1] = gy;
    d_.groups[2] = gz;
    backend_.recording_.stream->record(d_);
  }

 private:
  VulkanBackend& backend_;
  compute::Dispatch d_;
};

VulkanBackend::VulkanBackend(const VulkanOptions& options)
    : context_(std::make_unique<compute::Context>(
          compute::ContextOptions{options.device, options.validation, options.imitate_discrete_gpu})) {
  // The shared-tiles kernel needs 256 invocations per workgroup; the register blocks 16.
  const bool can_share = context_->properties().limits.maxComputeWorkGroupInvocations >= 256;
  shared_tiles_ = can_share && (options.gemm == GemmKernel::SharedTiles ||
                                (options.gemm == GemmKernel::ByDevice && !context_->info().is_cpu));
  if (options.gemm == GemmKernel::SharedTiles && !can_share)
    throw compute::Error("the shared-tiles GEMM needs 256 invocations per workgroup; device '" +
                         context_->info().name + "' allows " +
                         std::to_string(context_->properties().limits.maxComputeWorkGroupInvocations));
}

VulkanBackend::~VulkanBackend() {
  for (auto& plan : plans_)
    if (plan.stream) plan.stream->wait();
}

std::string VulkanBackend::describe() const {
  const auto& info = context_->info();
  return "vulkan (device " + std::to_string(info.index) + ": " + info.name + ", " + info.type + ", driver " +
         info.driver + (shared_tiles_ ? ", GEMM in shared-memory tiles" : ", GEMM in register blocks") +
         (context_->memory().device_memory_mappable() ? ", tensors in mapped memory" : ", tensors in device memory") +
         (context_->imitates_discrete_gpu() ? " (imitating a discrete GPU)" : "") +
         (context_->validation_enabled() ? ", validation on" : "") + ")";
}

uint32_t VulkanBackend::create_buffer(uint64_t floats, HostAccess access) {
  TensorMemory memory;
  const size_t bytes = size_t(floats) * 4;
  memory.device = std::make_unique<compute::Buffer>(
      *context_, bytes, access == HostAccess::Result ? compute::MemoryUse::Readback : compute::MemoryUse::Device);
  if (access == HostAccess::Input && !memory.device->mapped())
    memory.staging = std::make_unique<compute::Buffer>(*context_, bytes, compute::MemoryUse::Upload);
  buffers_.push_back(std::move(memory));
  return static_cast<uint32_t>(buffers_.size() - 1);
}

void VulkanBackend::write_dense(const Tensor& t, std::span<const float> dense) {
  TensorMemory& memory = buffers_.at(t.buffer);
  compute::Buffer& target = memory.staging ? *memory.staging : *memory.device;
  if (auto* mapped = static_cast<float*>(target.mapped())) {  // rows straight into the mapping
    for (uint32_t g = 0; g < t.groups; ++g)
      for (uint32_t r = 0; r < t.rows; ++r)
        std::memcpy(mapped + t.offset + uint64_t(g) * t.group_stride + uint64_t(r) * t.ld,
                    dense.data() + (uint64_t(g) * t.rows + r) * t.cols, t.cols * sizeof(float));
    return;
  }
  const uint64_t first = t.offset, count = t.span();
  std::vector<float> staged(count);
  if (t.elements() != count)  // gaps between the rows: keep what lies there
    target.read(first * 4, std::as_writable_bytes(std::span(staged)));
  size_t i = 0;
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) staged[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c] = dense[i++];
  target.write(first * 4, std::as_bytes(std::span(staged)));
}

std::vector<float> VulkanBackend::read_dense(const Tensor& t) {
  std::vector<float> staged(t.span());
  buffer(t).read(uint64_t(t.offset) * 4, std::as_writable_bytes(std::span(staged)));
  std::vector<float> out;
  out.reserve(t.elements());
  for (uint32_t g = 0; g < t.groups; ++g)
    for (uint32_t r = 0; r < t.rows; ++r)
      for (uint32_t c = 0; c < t.cols; ++c) out.push_back(staged[uint64_t(g) * t.group_stride + uint64_t(r) * t.ld + c]);
  return out;
}

void VulkanBackend::begin_recording() { recording_ = {{}, std::make_unique<compute::Stream>(*context_, profiling()), {}}; }

PlanId VulkanBackend::end_recording() {
  recording_.stream->finish();
  plans_.push_back(std::move(recording_));
  recording_ = {};
  return static_cast<PlanId>(plans_.size() - 1);
}

void VulkanBackend::on_op_begin() { recording_.op_first_command.push_back(recording_.stream->command_count()); }

void VulkanBackend::submit_plan(PlanId plan) { plans_.at(plan).stream->submit(); }
void VulkanBackend::wait_plan(PlanId plan) { plans_.at(plan).stream->wait(); }

void VulkanBackend::release_plan(PlanId plan) {
  plans_.at(plan).stream->wait();
  plans_.at(plan) = {};
}

PlanStats VulkanBackend::plan_stats(PlanId plan) const {
  const auto& stream = *plans_.at(plan).stream;
  PlanStats stats;
  stats.dispatches = stream.dispatch_count();
  stats.copies = stream.command_count() - stream.dispatch_count();
  stats.barriers = stream.barrier_count();
  stats.device_ms = stream.last_milliseconds();
  return stats;
}

// The time of each op: the sum over its commands (an upload to mapped memory has none).
std::vector<double> VulkanBackend::op_milliseconds(PlanId plan) const {
  const Plan& p = plans_.at(plan);
  const std::vector<double> commands = p.stream->command_milliseconds();
  if (commands.empty()) return {};
  std::vector<double> ops(p.op_first_command.size(), 0.0);
  for (size_t op = 0; op < ops.size(); ++op) {
    const size_t end = op + 1 < ops.size() ? p.op_first_command[op + 1] : commands.size();
    for (size_t c = p.op_first_command[op]; c < end; ++c) ops[op] += commands[c];
  }
  return ops;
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

void VulkanBackend::record_upload(const Tensor& t) {
  const TensorMemory& memory = buffers_.at(t.buffer);
  if (!memory.staging) return;  // the host wrote it where the kernels read it
  const size_t offset = size_t(t.offset) * 4;
  recording_.stream->record_copy(*memory.staging, offset, *memory.device, offset, std::max<size_t>(t.span() * 4, 4));
}

void VulkanBackend::record_gather_windows(const Tensor& table, const Tensor& index, uint32_t window, const Tensor& dst) {
  const bool quads = table.cols % 4 == 0 && table.offset % 4 == 0 && dst.offset % 4 == 0 && dst.ld % 4 == 0;
  Dispatcher d(*this, {"gather_windows", {Binding::Texel, Binding::Storage, Binding::Storage, Binding::Image}, 10 * 4,
                       {kElementwiseGroup, quads ? 1u : 0u}, kElementwiseGroup});
  const uint32_t t_off = d.texel(table, false), i_off = d.storage(index, false), d_off = d.storage(dst, true);
  const uint32_t dq_off = d.texel(dst, true);
  d.record({t_off, table.ld, table.cols, i_off, index.ld, d_off, dq_off, dst.ld, dst.cols, window},
           ceil_div(quads ? dst.cols / 4 : dst.cols, kElementwiseGroup), dst.rows);
}

// C (m x n per group) = sum over k of A(i, r) B(r, j), through gemm.glsl. C is stored in vec4
// image stores where four columns belong to it, element by element in its last quad when n is
// not a multiple of 4: what lies beside a column-range view is never written.
void VulkanBackend::gemm(GemmOperand a, GemmOperand b, const Tensor& c, uint32_t m, uint32_t n, uint32_t k,
                         Epilogue mode, const Tensor* bias, const Tensor* aux, const Tensor* bias_grad) {
  const Tensor* bias_tensor = bias_grad ? bias_grad : bias;  // one group stride serves either
  if (!shared_tiles_) {
    // Register blocks: 16x16 outputs per invocation (smaller for small matrices), 16 invocations
    // along the rows per workgroup, one column block per workgroup (see docs/performance.md).
    const uint32_t tile = block_for(std::min(m, n), 16), lx = 16;
    Dispatcher d(*this, {"gemm_t" + std::to_string(tile),
                         {Binding::Texel, Binding::Texel, Binding::Image, Binding::Texel, Binding::Texel,
                          Binding::Storage, Binding::Storage},
                         19 * 4,
                         {lx, a.along_r ? 1u : 0u, b.along_r ? 1u : 0u, uint32_t(mode), 0u, 0u, bits(kLeakyReluSlope)},
                         lx});
    const uint32_t a_off = d.texel(a.t, false), b_off = d.texel(b.t, false), c_off = d.texel(c, true);
    const uint32_t bias_off = d.texel(bias ? *bias : a.t, false), aux_off = d.texel(aux ? *aux : a.t, false);
    const uint32_t db_off = d.storage(bias_grad ? *bias_grad : c, true), cs_off = d.storage(c, true);
    d.record({m, n, k, a_off, a.t.ld, a.t.group_stride, b_off, b.t.ld, b.t.group_stride, c_off, c.ld, c.group_stride,
              bias_off, bias_tensor ? bias_tensor->group_stride : 0u, aux_off, aux ? aux->ld : 0u,
              aux ? aux->group_stride : 0u, db_off, cs_off},
             ceil_div(ceil_div(m, tile), lx), ceil_div(n, tile), c.groups);
    return;
  }
  // Shared tiles: 64x64 blocks of C where that still gives a few waves of workgroups on a large
  // GPU (256 and more), else 32x32; weight gradients with few blocks and a long reduction also
  // split it into slices (at least 128 of r each, at most 8), added by a second, fixed-order pass.
  const uint32_t groups = c.groups;
  const uint32_t bq = uint64_t(ceil_div(m, 64)) * ceil_div(n, 64) * groups >= 256 ? 16 : 8, block = 4 * bq;
  const uint64_t grid = uint64_t(ceil_div(m, block)) * ceil_div(n, block) * groups;
  const uint32_t splits = mode == Epilogue::BiasGrad && grid < 256 ? std::clamp(k / 128, 1u, 8u) : 1u;
  compute::KernelSpec spec{"gemm_shared",
                           {Binding::Texel, Binding::Texel, Binding::Image, Binding::Texel, Binding::Texel,
                            Binding::Storage, Binding::Storage},
                           19 * 4,
                           {bq, a.along_r ? 1u : 0u, b.along_r ? 1u : 0u, uint32_t(mode), bq, splits,
                            bits(kLeakyReluSlope)},
                           bq * bq};
  // With splits, the slices' partial C and bias gradients go to this plan's scratch layers.
  const compute::Buffer* out = &buffer(c);
  const compute::Buffer* out_db = bias_grad ? &buffer(*bias_grad) : out;
  uint64_t c_first = c.offset, c_span = c.span(), db_first = bias_grad ? bias_grad->offset : c.offset;
  uint64_t db_span = bias_grad ? bias_grad->span() : c.span();
  uint32_t c_ld = c.ld, c_gs = c.group_stride, db_gs = bias_tensor ? bias_tensor->group_stride : 0u;
  if (splits > 1) {
    c_ld = padded_ld(n);
    c_gs = m * c_ld;
    db_gs = padded_ld(m);
    c_first = db_first = 0;
    c_span = uint64_t(groups) * splits * c_gs;
    db_span = uint64_t(groups) * splits * db_gs;
    recording_.scratch.push_back(std::make_unique<compute::Buffer>(*context_, c_span * 4));
    out = recording_.scratch.back().get();
    recording_.scratch.push_back(std::make_unique<compute::Buffer>(*context_, db_span * 4));
    out_db = recording_.scratch.back().get();
  }
  Dispatcher d(*this, spec);
  const uint32_t a_off = d.texel(a.t, false), b_off = d.texel(b.t, false);
  const uint32_t c_off = d.texel(*out, c_first, c_span, true);
  const uint32_t bias_off = d.texel(bias ? *bias : a.t, false), aux_off = d.texel(aux ? *aux : a.t, false);
  const uint32_t db_off = d.storage(*out_db, db_first, db_span, true), cs_off = d.storage(*out, c_first, c_span, true);
  d.record({m, n, k, a_off, a.t.ld, a.t.group_stride, b_off, b.t.ld, b.t.group_stride, c_off, c_ld, c_gs, bias_off,
            db_gs, aux_off, aux ? aux->ld : 0u, aux ? aux->group_stride : 0u, db_off, cs_off},
           ceil_div(m, block), ceil_div(n, block), groups * splits);
  if (splits == 1) return;
  Dispatcher sum(*this, {"gemm_split_sum", std::vector<Binding>(4, Binding::Storage), 12 * 4, {kElementwiseGroup},
                         kElementwiseGroup});
  const uint32_t p_off = sum.storage(*out, 0, c_span, false), o_off = sum.storage(c, true);
  const uint32_t pdb_off = sum.storage(*out_db, 0, db_span, false), dbo_off = sum.storage(*bias_grad, true);
  sum.record({p_off, c_ld, c_gs, o_off, c.ld, c.group_stride, pdb_off, db_gs, dbo_off, bias_grad->group_stride, n, splits},
             ceil_div(n, kElementwiseGroup), m, groups);
}

void VulkanBackend::record_linear(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, Activation act) {
  const Epilogue mode = act == Activation::Relu        ? Epilogue::BiasRelu
                        : act == Activation::Tanh      ? Epilogue::BiasTanh
                        : act == Activation::LeakyRelu ? Epilogue::BiasLeaky
                                                       : Epilogue::Bias;
  gemm({x, true}, {w, true}, y, x.rows, w.rows, x.cols, mode, &b, nullptr, nullptr);
}

void VulkanBackend::record_linear_backward_input(const Tensor& dy, const Tensor& w, const Tensor& dx,
                                                 const Tensor* activation_output, Activation activation) {
  const Epilogue mode = !activation_output                   ? Epilogue::Store
                        : activation == Activation::LeakyRelu ? Epilogue::MaskLeaky
                                                              : Epilogue::MaskRelu;
  gemm({dy, true}, {w, false}, dx, dy.rows, w.cols, w.rows, mode, nullptr, activation_output, nullptr);
}

void VulkanBackend::record_linear_backward_params(const Tensor& dy, const Tensor& x, const Tensor& dw,
                                                  const Tensor& db) {
  gemm({dy, false}, {x, false}, dw, dy.cols, x.cols, x.rows, Epilogue::BiasGrad, nullptr, nullptr, &db);
}

void VulkanBackend::record_onehot(const Tensor& labels, const Tensor& dst) {
  Dispatcher d(*this, {"onehot", {Binding::Storage, Binding::Storage}, 6 * 4, {kElementwiseGroup}, kElementwiseGroup});
  const uint32_t l_off = d.storage(labels, false), d_off = d.storage(dst, true);
  d.record({l_off, labels.ld, d_off, dst.ld, dst.rows, dst.cols}, ceil_div(dst.rows, kElementwiseGroup));
}

void VulkanBackend::record_reparameterize(const Tensor& stats, const Tensor& control, uint32_t stream,
                                          const Tensor& eps, const Tensor& z, const Tensor& kl_rows) {
  Dispatcher d(*this, {"reparameterize", std::vector<Binding>(5, Binding::Storage), 12 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t s_off = d.storage(stats, false), c_off = d.storage(control, false), e_off = d.storage(eps, true),
                 z_off = d.storage(z, true), k_off = d.storage(kl_rows, true);
  d.record({s_off, stats.ld, c_off, e_off, eps.ld, z_off, z.ld, k_off, kl_rows.ld, stats.rows, eps.cols, stream},
           ceil_div(stats.rows, kElementwiseGroup));
}

void VulkanBackend::record_reparameterize_backward(const Tensor& stats, const Tensor& eps, const Tensor& dz,
                                                   float kl_scale, const Tensor& dstats) {
  Dispatcher d(*this, {"reparameterize_backward", std::vector<Binding>(4, Binding::Storage), 11 * 4,
                       {kElementwiseGroup}, kElementwiseGroup});
  const uint32_t s_off = d.storage(stats, false), e_off = d.storage(eps, false), z_off = d.storage(dz, false),
                 o_off = d.storage(dstats, true);
  d.record({s_off, stats.ld, e_off, eps.ld, z_off, dz.ld, o_off, dstats.ld, stats.rows, eps.cols, bits(kl_scale)},
           ceil_div(stats.rows, kElementwiseGroup));
}

// The reductions run one workgroup per column (AdaIN) or per row or segment (MSE, segment sums)
// through reduce.glsl's fixed tree: the same order on every run, and the CPU twin's order.
void VulkanBackend::record_adain(const Tensor& x, const Tensor& y, float alpha, float eps, const Tensor& out) {
  Dispatcher d(*this, {"adain", std::vector<Binding>(3, Binding::Storage), 11 * 4, {}, kReduceGroup});
  const uint32_t x_off = d.storage(x, false), y_off = d.storage(y, false), o_off = d.storage(out, true);
  d.record({x_off, x.ld, x.rows, y_off, y.ld, y.rows, o_off, out.ld, x.cols, bits(alpha), bits(eps)}, x.cols);
}

void VulkanBackend::record_adain_backward(const Tensor& x, const Tensor& y, float alpha, float eps,
                                          const Tensor& dout, const Tensor& dx, const Tensor& dy) {
  Dispatcher d(*this, {"adain_backward", std::vector<Binding>(5, Binding::Storage), 15 * 4, {}, kReduceGroup});
  const uint32_t x_off = d.storage(x, false), y_off = d.storage(y, false), g_off = d.storage(dout, false),
                 dx_off = d.storage(dx, true), dy_off = d.storage(dy, true);
  d.record({x_off, x.ld, x.rows, y_off, y.ld, y.rows, g_off, dout.ld, dx_off, dx.ld, dy_off, dy.ld, x.cols, bits(alpha),
            bits(eps)},
           x.cols);
}

void VulkanBackend::record_mse(const Tensor& y, const Tensor& target, const Tensor* row_weights, float grad_scale,
                               bool through_tanh, const Tensor& dy, const Tensor& sq_rows) {
  Dispatcher d(*this, {"mse", std::vector<Binding>(5, Binding::Storage), 15 * 4, {}, 64});
  const uint32_t y_off = d.storage(y, false), t_off = d.storage(target, false);
  const uint32_t w_off = d.storage(row_weights ? *row_weights : y, false);
  const uint32_t d_off = d.storage(dy, true), s_off = d.storage(sq_rows, true);
  d.record({y_off, y.ld, t_off, target.ld, target.rows, w_off, row_weights ? row_weights->ld : 0u, d_off, dy.ld, s_off,
            sq_rows.ld, y.rows, y.cols, bits(grad_scale), through_tanh ? 1u : 0u},
           ceil_div(y.rows, 4));  // 4 rows per workgroup
}

void VulkanBackend::record_cross_entropy(const Tensor& logits, const Tensor& labels, float grad_scale,
                                         const Tensor& d_logits, const Tensor& loss_rows) {
  Dispatcher d(*this, {"cross_entropy", std::vector<Binding>(4, Binding::Storage), 11 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t l_off = d.storage(logits, false), y_off = d.storage(labels, false), d_off = d.storage(d_logits, true),
                 s_off = d.storage(loss_rows, true);
  d.record({l_off, logits.ld, y_off, labels.ld, d_off, d_logits.ld, s_off, loss_rows.ld, logits.rows, logits.cols,
            bits(grad_scale)},
           ceil_div(logits.rows, kElementwiseGroup));
}

void VulkanBackend::record_add_scaled(const Tensor& a, const Tensor& b, float scale, const Tensor& out) {
  Dispatcher d(*this, {"add_scaled", std::vector<Binding>(3, Binding::Storage), 9 * 4, {kElementwiseGroup}, kElementwiseGroup});
  const uint32_t a_off = d.storage(a, false), b_off = d.storage(b, false), o_off = d.storage(out, true);
  d.record({a_off, a.ld, b_off, b.ld, o_off, out.ld, a.rows, a.cols, bits(scale)}, ceil_div(a.cols, kElementwiseGroup),
           a.rows);
}

void VulkanBackend::record_segment_sums(const Tensor& values, uint32_t segment, float scale, const Tensor& out) {
  Dispatcher d(*this, {"segment_sums", std::vector<Binding>(2, Binding::Storage), 6 * 4, {}, kReduceGroup});
  const uint32_t v_off = d.storage(values, false), o_off = d.storage(out, true);
  d.record({v_off, values.ld, o_off, out.ld, segment, bits(scale)}, out.rows);
}

void VulkanBackend::record_store_in_slot(const Tensor& values, const Tensor& control, const Tensor& ring) {
  Dispatcher d(*this, {"store_in_slot", std::vector<Binding>(3, Binding::Storage), 7 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t v_off = d.storage(values, false), c_off = d.storage(control, false), r_off = d.storage(ring, true);
  d.record({v_off, values.ld, c_off, r_off, ring.ld, ring.rows, values.rows}, ceil_div(values.rows, kElementwiseGroup));
}

void VulkanBackend::record_adam(const Tensor& params, const Tensor& grads, const Tensor& m, const Tensor& v,
                                const Tensor& control, const AdamConfig& config) {
  for (const Tensor* t : {&params, &grads, &m, &v})
    if (t->offset % 4) throw std::invalid_argument("adam: flat tensors must start on a multiple of 4 floats");
  Dispatcher d(*this, {"adam",
                       {Binding::Texel, Binding::Texel, Binding::Texel, Binding::Texel, Binding::Image, Binding::Image,
                        Binding::Image, Binding::Storage},
                       9 * 4,
                       {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t p_off = d.texel(params, false), g_off = d.texel(grads, false), m_off = d.texel(m, false),
                 v_off = d.texel(v, false);
  d.texel(params, true);
  d.texel(m, true);
  d.texel(v, true);
  const uint32_t c_off = d.storage(control, false);
  d.record({p_off, g_off, m_off, v_off, c_off, params.cols, bits(config.beta1), bits(config.beta2), bits(config.epsilon)},
           ceil_div(ceil_div(params.cols, 4), kElementwiseGroup));
}

// The ops over time: one invocation per output element, or per clip and column for those that
// sum over a clip's frames, in grid-stride loops (shaders/time_windows.comp).
void VulkanBackend::record_time_windows(const Tensor& x, uint32_t frames, TimeWindow window, const Tensor& dst) {
  Dispatcher d(*this, {"time_windows", std::vector<Binding>(2, Binding::Storage), 11 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, d_off, dst.ld, x.cols, frames, window.steps(frames), window.size, window.stride, window.padding,
            uint32_t(total)},
           grid_for(total));
}

void VulkanBackend::record_time_windows_backward(const Tensor& d_windows, uint32_t frames, TimeWindow window,
                                                 const Tensor& dx) {
  Dispatcher d(*this, {"time_windows_backward", std::vector<Binding>(2, Binding::Storage), 11 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t g_off = d.storage(d_windows, false), dx_off = d.storage(dx, true);
  const uint64_t total = dx.elements();
  d.record({g_off, d_windows.ld, dx_off, dx.ld, dx.cols, frames, window.steps(frames), window.size, window.stride,
            window.padding, uint32_t(total)},
           grid_for(total));
}

void VulkanBackend::record_repeat_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  Dispatcher d(*this, {"repeat_rows", std::vector<Binding>(2, Binding::Storage), 8 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, d_off, dst.ld, x.cols, count, uint32_t(total), bits(scale)}, grid_for(total));
}

void VulkanBackend::record_sum_rows(const Tensor& x, uint32_t count, float scale, const Tensor& dst) {
  Dispatcher d(*this, {"sum_rows", std::vector<Binding>(2, Binding::Storage), 8 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, d_off, dst.ld, x.cols, count, uint32_t(total), bits(scale)}, grid_for(total));
}

void VulkanBackend::record_instance_norm(const Tensor& x, uint32_t frames, float eps, const Tensor& dst) {
  Dispatcher d(*this, {"instance_norm", std::vector<Binding>(2, Binding::Storage), 8 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), d_off = d.storage(dst, true);
  const uint64_t total = uint64_t(x.rows / frames) * x.cols;
  d.record({x_off, x.ld, d_off, dst.ld, x.cols, frames, uint32_t(total), bits(eps)}, grid_for(total));
}

void VulkanBackend::record_instance_norm_backward(const Tensor& x, const Tensor& d_out, uint32_t frames, float eps,
                                                  const Tensor& dx) {
  Dispatcher d(*this, {"instance_norm_backward", std::vector<Binding>(3, Binding::Storage), 10 * 4,
                       {kElementwiseGroup}, kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), g_off = d.storage(d_out, false), dx_off = d.storage(dx, true);
  const uint64_t total = uint64_t(x.rows / frames) * x.cols;
  d.record({x_off, x.ld, g_off, d_out.ld, dx_off, dx.ld, x.cols, frames, uint32_t(total), bits(eps)}, grid_for(total));
}

void VulkanBackend::record_clip_affine(const Tensor& x, const Tensor& scale_shift, uint32_t frames, const Tensor& dst) {
  Dispatcher d(*this, {"clip_affine", std::vector<Binding>(3, Binding::Storage), 9 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), s_off = d.storage(scale_shift, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, s_off, scale_shift.ld, d_off, dst.ld, x.cols, frames, uint32_t(total)}, grid_for(total));
}

void VulkanBackend::record_clip_affine_backward(const Tensor& x, const Tensor& scale_shift, const Tensor& d_out,
                                                uint32_t frames, const Tensor& dx, const Tensor& d_scale_shift) {
  Dispatcher d(*this, {"clip_affine_backward", std::vector<Binding>(5, Binding::Storage), 13 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), s_off = d.storage(scale_shift, false), g_off = d.storage(d_out, false);
  const uint32_t dx_off = d.storage(dx, true), ds_off = d.storage(d_scale_shift, true);
  const uint64_t total = uint64_t(x.rows / frames) * x.cols;
  d.record({x_off, x.ld, s_off, scale_shift.ld, g_off, d_out.ld, dx_off, dx.ld, ds_off, d_scale_shift.ld, x.cols, frames,
            uint32_t(total)},
           grid_for(total));
}

void VulkanBackend::record_frame_differences(const Tensor& x, uint32_t frames, float scale, const Tensor& dst) {
  Dispatcher d(*this, {"frame_differences", std::vector<Binding>(2, Binding::Storage), 8 * 4, {kElementwiseGroup, 0u},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, d_off, dst.ld, x.cols, frames, uint32_t(total), bits(scale)}, grid_for(total));
}

void VulkanBackend::record_frame_differences_backward(const Tensor& d_differences, uint32_t frames, float scale,
                                                      const Tensor& dx) {
  Dispatcher d(*this, {"frame_differences", std::vector<Binding>(2, Binding::Storage), 8 * 4, {kElementwiseGroup, 1u},
                       kElementwiseGroup});  // its backward: specialization constant 1
  const uint32_t g_off = d.storage(d_differences, false), dx_off = d.storage(dx, true);
  const uint64_t total = dx.elements();
  d.record({g_off, d_differences.ld, dx_off, dx.ld, dx.cols, frames, uint32_t(total), bits(scale)}, grid_for(total));
}

void VulkanBackend::record_score_loss(const Tensor& scores, const Tensor& labels, ScoreLoss loss, float grad_scale,
                                      const Tensor& d_scores, const Tensor& loss_rows) {
  Dispatcher d(*this, {"score_loss", std::vector<Binding>(4, Binding::Storage), 12 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t s_off = d.storage(scores, false), y_off = d.storage(labels, false), d_off = d.storage(d_scores, true),
                 l_off = d.storage(loss_rows, true);
  d.record({s_off, scores.ld, y_off, labels.ld, d_off, d_scores.ld, l_off, loss_rows.ld, scores.rows, scores.cols,
            uint32_t(loss), bits(grad_scale)},
           ceil_div(scores.rows, kElementwiseGroup));
}

void VulkanBackend::record_scale_by_activation(const Tensor& x, const Tensor& activation_output, Activation activation,
                                               const Tensor& dst) {
  Dispatcher d(*this, {"scale_by_activation", std::vector<Binding>(3, Binding::Storage), 9 * 4, {kElementwiseGroup},
                       kElementwiseGroup});
  const uint32_t x_off = d.storage(x, false), a_off = d.storage(activation_output, false), d_off = d.storage(dst, true);
  const uint64_t total = dst.elements();
  d.record({x_off, x.ld, a_off, activation_output.ld, d_off, dst.ld, x.cols, uint32_t(total),
            bits(activation == Activation::LeakyRelu ? kLeakyReluSlope : 0.0f)},
           grid_for(total));
}

}  // namespace emovae::nn
