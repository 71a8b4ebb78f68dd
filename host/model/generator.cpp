#include "host/model/generator.h"

#include <stdexcept>

namespace emovae::model {

// Each plan's memory is declared after its Mlp: it is freed first, plans before tensors.
struct Generator::EncodePlan {
  explicit EncodePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<Mlp> encoder;
  nn::Allocations memory;
  nn::Tensor input, control, eps, z, kl;
  nn::PlanId means, samples;
};

struct Generator::DecodePlan {
  explicit DecodePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<Mlp> decoder;
  nn::Allocations memory;
  nn::Tensor input;
  nn::PlanId plan;
};

Generator::Generator(Model& model, uint32_t max_chunk) : model_(model), max_chunk_(max_chunk) {}
Generator::~Generator() = default;

uint32_t Generator::chunk_rows(uint32_t remaining) const {
  // Whole chunks, then the rest rounded up to a multiple of 64 (few distinct plans, little waste).
  return remaining >= max_chunk_ ? max_chunk_ : std::min(max_chunk_, (remaining + 63) / 64 * 64);
}

Generator::EncodePlan& Generator::encode_plan(uint32_t group, uint32_t rows) {
  auto& plan = encode_plans_[{group, rows}];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  plan = std::make_unique<EncodePlan>(b);
  const uint32_t latent = model_.config().latent;
  MlpShape shape = model_.encoder_shape();
  shape.only_group = int(group);
  plan->encoder = std::make_unique<Mlp>(b, model_.parameters(), shape, rows);
  nn::Allocations& memory = plan->memory;
  plan->input = memory.alloc(rows, model_.encoder_inputs(), true);
  plan->control = memory.alloc(1, nn::kControlFloats, true);
  plan->eps = memory.alloc(rows, latent);
  plan->z = memory.alloc(rows, latent);
  plan->kl = memory.alloc(rows, 1);
  b.begin_plan();
  plan->encoder->record_forward(plan->input);
  plan->means = memory.end_plan();
  b.begin_plan();
  plan->encoder->record_forward(plan->input);
  b.reparameterize(plan->encoder->output(), plan->control, group, plan->eps, plan->z, plan->kl);
  plan->samples = memory.end_plan();
  return *plan;
}

Generator::DecodePlan& Generator::decode_plan(uint32_t rows) {
  auto& plan = decode_plans_[rows];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  plan = std::make_unique<DecodePlan>(b);
  plan->decoder = std::make_unique<Mlp>(b, model_.parameters(), model_.decoder_shape(), rows);
  plan->input = plan->memory.alloc(rows, model_.decoder_inputs(), true);
  b.begin_plan();
  plan->decoder->record_forward(plan->input);
  plan->plan = plan->memory.end_plan();
  return *plan;
}

namespace {
// Rows of `width` values with a one-hot block of `labels` columns appended (none when 0).
std::vector<float> with_onehot(const float* rows, uint32_t count, uint32_t width, const uint32_t* labels,
                               uint32_t label_count, uint32_t padded_rows) {
  std::vector<float> out(size_t(padded_rows) * (width + label_count), 0.0f);
  for (uint32_t r = 0; r < count; ++r) {
    std::copy_n(rows + size_t(r) * width, width, out.data() + size_t(r) * (width + label_count));
    if (label_count) {  // models without conditioning (the evaluator) ignore the labels
      if (labels[r] >= label_count)
        throw std::invalid_argument("label " + std::to_string(labels[r]) + " is outside the model's " +
                                    std::to_string(label_count) + " emotions");
      out[size_t(r) * (width + label_count) + width + labels[r]] = 1.0f;
    }
  }
  return out;
}
}  // namespace

std::vector<float> Generator::encode(const std::vector<float>& features, uint32_t group,
                                     const std::vector<uint32_t>& labels, bool sample, uint64_t seed) {
  const ModelConfig& c = model_.config();
  const uint32_t rows = uint32_t(features.size() / c.features);
  if (features.size() != size_t(rows) * c.features || labels.size() != rows)
    throw std::invalid_argument("encode: " + std::to_string(features.size()) + " values are not rows of " +
                                std::to_string(c.features) + " features with one label each");
  if (group >= model_.encoder_groups()) throw std::invalid_argument("encode: the model has no encoder " + std::to_string(group));
  nn::Backend& b = model_.backend();
  std::vector<float> latents;
  latents.reserve(size_t(rows) * c.latent);
  uint64_t chunk_index = 0;
  for (uint32_t first = 0; first < rows; ++chunk_index) {
    const uint32_t count = std::min(rows - first, chunk_rows(rows - first));
    EncodePlan& plan = encode_plan(group, chunk_rows(rows - first));
    b.write(plan.input, with_onehot(features.data() + size_t(first) * c.features, count, c.features,
                                    labels.data() + first, c.labels, plan.input.rows));
    std::vector<float> out;
    if (sample) {
      b.write_control(plan.control, {seed, chunk_index, 0, 1, 1});
      b.run(plan.samples);
      out = b.read(plan.z);
      latents.insert(latents.end(), out.begin(), out.begin() + size_t(count) * c.latent);
    } else {
      b.run(plan.means);
      out = b.read(plan.encoder->output());  // [mu | logvar] per row
      for (uint32_t r = 0; r < count; ++r)
        latents.insert(latents.end(), out.begin() + size_t(r) * 2 * c.latent, out.begin() + size_t(r) * 2 * c.latent + c.latent);
    }
    first += count;
  }
  return latents;
}

std::vector<float> Generator::mix(const std::vector<float>& content_latents, const std::vector<float>& style_latents,
                                  const std::vector<LatentPair>& pairs) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const uint32_t content_rows = uint32_t(content_latents.size() / c.latent);
  const uint32_t style_rows = uint32_t(style_latents.size() / c.latent);
  uint32_t out_rows = 0;
  for (const auto& p : pairs) {
    if (p.content_count == 0 || p.style_count == 0) throw std::invalid_argument("mix: a clip without frames");
    if (p.content_first + p.content_count > content_rows || p.style_first + p.style_count > style_rows)
      throw std::invalid_argument("mix: a pair reaches past the latents it mixes");
    out_rows += p.content_count;
  }
  nn::Allocations memory(b);  // this call's latents and plan
  nn::Tensor zc = memory.alloc(content_rows, c.latent), zs = memory.alloc(style_rows, c.latent);
  nn::Tensor out = memory.alloc(out_rows, c.latent);
  b.write(zc, content_latents);
  b.write(zs, style_latents);
  // One AdaIN per pair, all in one plan; each pair's statistics are over its own two clips.
  b.begin_plan();
  uint32_t at = 0;
  for (const auto& p : pairs) {
    b.adain(zc.row_range(p.content_first, p.content_count), zs.row_range(p.style_first, p.style_count), p.alpha,
            c.adain_epsilon, out.row_range(at, p.content_count));
    at += p.content_count;
  }
  b.run(memory.end_plan());
  return b.read(out);
}

std::vector<float> Generator::decode(const std::vector<float>& latents, const std::vector<uint32_t>& labels) {
  const ModelConfig& c = model_.config();
  const uint32_t rows = uint32_t(latents.size() / c.latent);
  if (labels.size() != rows) throw std::invalid_argument("decode: one label per latent row is needed");
  nn::Backend& b = model_.backend();
  std::vector<float> features;
  features.reserve(size_t(rows) * c.features);
  for (uint32_t first = 0; first < rows;) {
    const uint32_t count = std::min(rows - first, chunk_rows(rows - first));
    DecodePlan& plan = decode_plan(chunk_rows(rows - first));
    b.write(plan.input, with_onehot(latents.data() + size_t(first) * c.latent, count, c.latent, labels.data() + first,
                                    c.labels, plan.input.rows));
    b.run(plan.plan);
    std::vector<float> out = b.read(plan.decoder->output());
    features.insert(features.end(), out.begin(), out.begin() + size_t(count) * c.features);
    first += count;
  }
  return features;
}

}  // namespace emovae::model
