#include "host/model/generator.h"

#include <algorithm>
#include <stdexcept>

#include "host/model/style_code.h"
#include "host/model/temporal.h"

namespace emovae::model {

// Each plan's memory is declared after its Mlp: it is freed first, plans before tensors.
struct Generator::EncodePlan {
  explicit EncodePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<Mlp> encoder;
  nn::Allocations memory;
  nn::Tensor frames, labels, control, input, eps, z, kl;
  nn::PlanId means, samples;
};

struct Generator::DecodePlan {
  explicit DecodePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<Mlp> decoder;
  nn::Allocations memory;
  nn::Tensor input, frames;
  nn::PlanId plan;
};

struct Generator::CodePlan {
  explicit CodePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<StylePass> style;
  nn::Allocations memory;
  nn::Tensor frames, clip_frames;
  nn::PlanId plan;
};

struct Generator::CodedPlan {
  explicit CodedPlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<ContentPass> content;
  std::unique_ptr<DecoderPass> decoder;
  nn::Allocations memory;
  nn::Tensor frames, codes, clip_frames;
  nn::PlanId plan;
};

struct Generator::StylizePlan {
  explicit StylizePlan(nn::Backend& b) : memory(b) {}
  std::unique_ptr<Mlp> encoder, decoder;
  std::unique_ptr<InstanceNorm> norm;
  nn::Allocations memory;
  nn::Tensor frames, labels, input, clip_frames, decoder_input;
  nn::PlanId plan;
};

std::vector<float> one_hot(const std::vector<uint32_t>& rows, uint32_t labels) {
  std::vector<float> weights(rows.size() * labels, 0.0f);
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r] >= labels)
      throw std::invalid_argument("label " + std::to_string(rows[r]) + " is outside the model's " + std::to_string(labels) +
                                  " labels");
    weights[r * labels + rows[r]] = 1.0f;
  }
  return weights;
}

Generator::Generator(Model& model, uint32_t max_chunk) : model_(model), max_chunk_(max_chunk) {}
Generator::~Generator() = default;

uint32_t Generator::chunk_rows(uint32_t remaining) const {
  // Whole chunks, then the rest rounded up to a multiple of 64 (few distinct plans, little waste).
  return remaining >= max_chunk_ ? max_chunk_ : std::min(max_chunk_, (remaining + 63) / 64 * 64);
}

std::unique_ptr<Generator::Table> Generator::upload(const Clips& clips) const {
  const ModelConfig& c = model_.config();
  const uint32_t rows = uint32_t(clips.features.size() / c.features);
  uint64_t total = 0;
  for (uint32_t n : clips.frames) total += n;
  if (clips.features.size() != size_t(rows) * c.features || total != rows)
    throw std::invalid_argument(std::to_string(clips.features.size()) + " values are not rows of " +
                                std::to_string(c.features) + " features in clips of the given lengths");
  auto table = std::make_unique<Table>(model_.backend());
  table->features = table->memory.alloc(std::max(rows, 1u), c.features);
  // A style-code model reads standardised features (ModelConfig::feature_spreads).
  if (rows) model_.backend().write(table->features, c.kind == ModelKind::StyleCode ? standardized_features(c, clips.features) : clips.features);
  table->references.reserve(size_t(rows) * 3);
  for (uint32_t first = 0, k = 0; k < clips.frames.size(); first += clips.frames[k++])
    for (uint32_t r = first; r < first + clips.frames[k]; ++r)
      table->references.insert(table->references.end(), {r, first, first + clips.frames[k] - 1});
  return table;
}

void Generator::write_references(const nn::Tensor& index, const std::vector<uint32_t>& references, uint32_t first,
                                 uint32_t count) const {
  std::vector<uint32_t> chunk(size_t(index.rows) * 3, 0);  // padding rows take row 0 (clip [0, 0])
  std::copy_n(references.begin() + size_t(first) * 3, size_t(count) * 3, chunk.begin());
  model_.backend().write_indices(index, chunk);
}

namespace {
// The frame model's calls (encode, mix, decode) on a model of clips would read networks it
// does not have: refused, naming what that model takes instead.
void require_frame_model(const ModelConfig& c, const char* call) {
  if (c.kind == ModelKind::Temporal || c.kind == ModelKind::StyleCode)
    throw std::invalid_argument(std::string(call) + ": a " + to_string(c.kind) + " model has no frame encoder or decoder (" +
                                (c.kind == ModelKind::Temporal ? "stylize" : "style_codes and stylize_with_codes") + ")");
}
}  // namespace

Generator::EncodePlan& Generator::encode_plan(Plans<EncodePlan>& plans, const nn::Tensor& table, uint32_t group,
                                              uint32_t rows) {
  auto& plan = plans[rows];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  const ModelConfig& c = model_.config();
  plan = std::make_unique<EncodePlan>(b);
  MlpShape shape = model_.encoder_shape();
  shape.only_group = int(group);
  plan->encoder = std::make_unique<Mlp>(b, model_.parameters(), shape, rows);
  nn::Allocations& memory = plan->memory;
  plan->frames = memory.alloc(rows, 3, nn::HostAccess::Input);
  if (c.labels) plan->labels = memory.alloc(rows, 1, nn::HostAccess::Input);
  plan->control = memory.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  plan->input = memory.alloc(rows, c.encoder_inputs());
  plan->eps = memory.alloc(rows, c.latent);
  plan->z = memory.alloc(rows, c.latent);
  plan->kl = memory.alloc(rows, 1);
  auto record_input = [&] {
    b.upload(plan->frames);
    b.gather_windows(table, plan->frames, c.window, plan->input.col_range(0, c.window_width()));
    if (c.labels) {
      b.upload(plan->labels);
      b.onehot(plan->labels, plan->input.col_range(c.window_width(), c.labels));
    }
    plan->encoder->record_forward(plan->input);
  };
  b.begin_plan();
  record_input();
  plan->means = memory.end_plan();
  b.begin_plan();
  b.upload(plan->control);
  record_input();
  b.reparameterize(plan->encoder->output(), plan->control, group, plan->eps, plan->z, plan->kl);
  plan->samples = memory.end_plan();
  return *plan;
}

Generator::DecodePlan& Generator::decode_plan(Plans<DecodePlan>& plans, const nn::Tensor* table, uint32_t rows) {
  auto& plan = plans[rows];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  const ModelConfig& c = model_.config();
  plan = std::make_unique<DecodePlan>(b);
  plan->decoder = std::make_unique<Mlp>(b, model_.parameters(), model_.decoder_shape(), rows);
  plan->input = plan->memory.alloc(rows, c.decoder_inputs(), nn::HostAccess::Input);
  if (table) plan->frames = plan->memory.alloc(rows, 3, nn::HostAccess::Input);
  b.begin_plan();
  b.upload(plan->input);
  if (table) {  // the frames a residual decoder changes, beside latent and label
    b.upload(plan->frames);
    b.gather_windows(*table, plan->frames, c.window, plan->input.col_range(c.latent + c.labels, c.window_width()));
  }
  plan->decoder->record_forward(plan->input);
  plan->plan = plan->memory.end_plan();
  return *plan;
}

std::vector<float> Generator::encode(const Clips& clips, uint32_t group, const std::vector<uint32_t>& labels, bool sample,
                                     uint64_t seed) {
  const ModelConfig& c = model_.config();
  require_frame_model(c, "encode");
  const uint32_t rows = uint32_t(clips.features.size() / c.features);
  if (labels.size() != rows) throw std::invalid_argument("encode: one label per frame is needed");
  if (group >= model_.encoder_groups()) throw std::invalid_argument("encode: the model has no encoder " + std::to_string(group));
  for (uint32_t label : labels)
    if (c.labels && label >= c.labels)
      throw std::invalid_argument("label " + std::to_string(label) + " is outside the model's " + std::to_string(c.labels) +
                                  " emotions");
  nn::Backend& b = model_.backend();
  const auto table = upload(clips);
  Plans<EncodePlan> plans;
  std::vector<float> latents;
  latents.reserve(size_t(rows) * c.latent);
  uint64_t chunk_index = 0;
  for (uint32_t first = 0; first < rows; ++chunk_index) {
    const uint32_t count = std::min(rows - first, chunk_rows(rows - first));
    EncodePlan& plan = encode_plan(plans, table->features, group, chunk_rows(rows - first));
    write_references(plan.frames, table->references, first, count);
    if (c.labels) {
      std::vector<float> chunk_labels(plan.labels.rows, 0.0f);
      for (uint32_t r = 0; r < count; ++r) chunk_labels[r] = float(labels[first + r]);
      b.write(plan.labels, chunk_labels);
    }
    std::vector<float> out;
    if (sample) {
      b.write_control(plan.control, {seed, chunk_index, 0, 1, 1});
      b.run(plan.samples);
      out = b.read(plan.z.row_range(0, count));
      latents.insert(latents.end(), out.begin(), out.end());
    } else {
      b.run(plan.means);
      out = b.read(plan.encoder->output().row_range(0, count).col_range(0, c.latent));  // mu of [mu | logvar]
      latents.insert(latents.end(), out.begin(), out.end());
    }
    first += count;
  }
  return latents;
}

std::vector<float> Generator::mix(const std::vector<float>& content_latents, const std::vector<float>& style_latents,
                                  const std::vector<LatentPair>& pairs) {
  const ModelConfig& c = model_.config();
  require_frame_model(c, "mix");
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

std::vector<float> Generator::decode(const std::vector<float>& latents, const std::vector<float>& label_weights,
                                     const Clips* base, const std::vector<uint32_t>* base_rows,
                                     const std::vector<float>& gains) {
  const ModelConfig& c = model_.config();
  require_frame_model(c, "decode");
  const uint32_t rows = uint32_t(latents.size() / c.latent);
  if (label_weights.size() != size_t(rows) * c.labels)
    throw std::invalid_argument("decode: one row of label weights per latent row is needed");
  if (!gains.empty() && gains.size() != rows) throw std::invalid_argument("decode: one gain per latent row is needed");
  if (c.residual && (!base || !base_rows || base_rows->size() != rows))
    throw std::invalid_argument("decode: a residual model needs the frame each latent row changes");
  nn::Backend& b = model_.backend();
  const auto table = c.residual ? upload(*base) : nullptr;
  if (table)
    for (uint32_t row : *base_rows)
      if (size_t(row) * 3 >= table->references.size()) throw std::invalid_argument("decode: a base row past its clips");
  Plans<DecodePlan> plans;
  const uint32_t middle = (c.window - 1) / 2 * c.features;  // the frame a window is centred on
  std::vector<float> features;
  features.reserve(size_t(rows) * c.features);
  for (uint32_t first = 0; first < rows;) {
    const uint32_t count = std::min(rows - first, chunk_rows(rows - first));
    DecodePlan& plan = decode_plan(plans, table ? &table->features : nullptr, chunk_rows(rows - first));
    const uint32_t width = c.decoder_inputs();
    std::vector<float> input(size_t(plan.input.rows) * width, 0.0f);
    for (uint32_t r = 0; r < count; ++r) {
      std::copy_n(latents.data() + size_t(first + r) * c.latent, c.latent, input.data() + size_t(r) * width);
      std::copy_n(label_weights.data() + size_t(first + r) * c.labels, c.labels, input.data() + size_t(r) * width + c.latent);
    }
    b.write(plan.input, input);
    if (table) {
      std::vector<uint32_t> refs;
      for (uint32_t r = 0; r < count; ++r) {
        const uint32_t* ref = table->references.data() + size_t((*base_rows)[first + r]) * 3;
        refs.insert(refs.end(), ref, ref + 3);
      }
      write_references(plan.frames, refs, 0, count);
    }
    b.run(plan.plan);
    std::vector<float> out = b.read(plan.decoder->output().row_range(0, count).col_range(middle, c.features));
    if (table)  // the change, added to the frame it changes
      for (uint32_t r = 0; r < count; ++r) {
        const float gain = gains.empty() ? 1.0f : gains[first + r];
        for (uint32_t k = 0; k < c.features; ++k)
          out[size_t(r) * c.features + k] =
              base->features[size_t((*base_rows)[first + r]) * c.features + k] + gain * out[size_t(r) * c.features + k];
      }
    features.insert(features.end(), out.begin(), out.end());
    first += count;
  }
  return features;
}

Generator::StylizePlan& Generator::stylize_plan(Plans<StylizePlan>& plans, const nn::Tensor& table, uint32_t clips) {
  auto& plan = plans[clips];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  const ModelConfig& c = model_.config();
  const uint32_t rows = clips * kTemporalClip, steps = clips * kTemporalSteps;
  plan = std::make_unique<StylizePlan>(b);
  MlpShape encoder = model_.encoder_shape(), decoder = model_.decoder_shape();
  encoder.only_group = decoder.only_group = 0;  // inference: no gradients
  plan->encoder = std::make_unique<Mlp>(b, model_.parameters(), encoder, rows);
  plan->decoder = std::make_unique<Mlp>(b, model_.parameters(), decoder, steps);
  plan->norm = std::make_unique<InstanceNorm>(b, c.latent, c.adain_epsilon);
  nn::Allocations& memory = plan->memory;
  plan->frames = memory.alloc(rows, 3, nn::HostAccess::Input);
  plan->labels = memory.alloc(steps, c.labels, nn::HostAccess::Input);  // each step's label weights
  plan->input = memory.alloc(rows, c.window_width());
  plan->clip_frames = memory.alloc(rows, c.features);
  plan->decoder_input = memory.alloc(steps, temporal_decoder_inputs(c));
  b.begin_plan();
  b.upload(plan->frames);
  b.upload(plan->labels);
  b.gather_windows(table, plan->frames, c.window, plan->input);
  b.gather_windows(table, plan->frames, 1, plan->clip_frames);
  record_step_frames(b, c, plan->clip_frames, plan->decoder_input);
  plan->encoder->record_forward(plan->input);
  plan->norm->record(plan->encoder->output(), plan->decoder_input.col_range(0, c.latent));
  // The label weights copied beside the latents (labels + 0 labels: exactly the weights).
  b.add_scaled(plan->labels, plan->labels, 0.0f, plan->decoder_input.col_range(c.latent, c.labels));
  plan->decoder->record_forward(plan->decoder_input);
  plan->plan = memory.end_plan();
  return *plan;
}

namespace {

// A piece the clip models stylise: `length` frames from table row `start`, inside its clip's
// rows [first, last] (a clip shorter than a piece repeats its last frame).
struct Piece {
  uint32_t start, first, last, clip, length;  // clip: its index among the clips
};

// Every clip cut into pieces of `length` frames every half piece, the last one ending on its
// last frame. A shorter clip is one piece: of `length` frames, or, with `short_multiple`, of its
// own frames rounded up to that multiple (the style-code model runs any multiple of its steps'
// 4 frames: a 24-frame clip is not read as 64 frames of which 40 stand still).
std::vector<Piece> pieces_of(const Clips& clips, uint32_t length, uint32_t short_multiple = 0) {
  std::vector<Piece> pieces;
  for (uint32_t first = 0, k = 0; k < clips.frames.size(); first += clips.frames[k++]) {
    const uint32_t n = clips.frames[k];
    if (n == 0) continue;
    if (n < length && short_multiple) {
      pieces.push_back({first, first, first + n - 1, k, (n + short_multiple - 1) / short_multiple * short_multiple});
      continue;
    }
    const uint32_t last_start = n > length ? n - length : 0;
    for (uint32_t s = 0;; s = std::min(s + length / 2, last_start)) {
      pieces.push_back({first + s, first, first + n - 1, k, length});
      if (s == last_start) break;
    }
  }
  return pieces;
}

// Pieces [done, done + count) of one length, at most `most` of them.
uint32_t run_of_pieces(const std::vector<Piece>& pieces, size_t done, uint32_t most) {
  uint32_t count = 0;
  while (done + count < pieces.size() && count < most && pieces[done + count].length == pieces[done].length) ++count;
  return count;
}

// The references (row, first, last) of each frame of pieces [done, done + count), of one length.
std::vector<uint32_t> piece_references(const std::vector<Piece>& pieces, size_t done, uint32_t count) {
  const uint32_t length = pieces[done].length;
  std::vector<uint32_t> refs(size_t(count) * length * 3);
  for (uint32_t p = 0; p < count; ++p)
    for (uint32_t f = 0; f < length; ++f) {
      const Piece& piece = pieces[done + p];
      uint32_t* ref = refs.data() + (size_t(p) * length + f) * 3;
      ref[0] = std::min(piece.start + f, piece.last), ref[1] = piece.first, ref[2] = piece.last;
    }
  return refs;
}

// The clips' frames plus gains[row] times each frame's change: the mean of its pieces' changes
// weighted by a triangle that peaks at each one's middle, so that they join without a step.
// run(first piece, pieces, references) runs that many pieces of one length (references: (row,
// first, last) of each of their frames) and returns their changes, a piece's length of rows of
// features each.
template <class Run>
std::vector<float> stylize_pieces(const Clips& clips, const std::vector<Piece>& pieces, uint32_t features, uint32_t most,
                                  const std::vector<float>& gains, Run run) {
  const size_t rows = clips.features.size() / features;
  std::vector<double> change(clips.features.size(), 0.0), weight(rows, 0.0);
  for (size_t done = 0; done < pieces.size();) {
    const uint32_t count = run_of_pieces(pieces, done, most), length = pieces[done].length;
    std::vector<uint32_t> refs = piece_references(pieces, done, count);
    const std::vector<float> out = run(done, count, refs);
    for (uint32_t p = 0; p < count; ++p) {
      const Piece& piece = pieces[done + p];
      for (uint32_t f = 0; f < length && piece.start + f <= piece.last; ++f) {
        const uint32_t row = piece.start + f;
        const double w = double(std::min(f + 1, length - f));
        weight[row] += w;
        for (uint32_t k = 0; k < features; ++k)
          change[size_t(row) * features + k] += w * out[(size_t(p) * length + f) * features + k];
      }
    }
    done += count;
  }
  std::vector<float> frames(clips.features.size());
  for (size_t row = 0; row < rows; ++row)
    for (uint32_t k = 0; k < features; ++k)
      frames[row * features + k] =
          clips.features[row * features + k] + gains[row] * float(change[row * features + k] / weight[row]);
  return frames;
}

// Plans of `size` pieces for `count` of them: the rest are padding (row 0, clip [0, 0]).
uint32_t plan_size(uint32_t count, uint32_t most) { return std::min(most, (count + 7) / 8 * 8); }  // few distinct plans

}  // namespace

std::vector<float> Generator::stylize(const Clips& clips, const std::vector<float>& label_weights,
                                     const std::vector<float>& gains) {
  const ModelConfig& c = model_.config();
  if (c.kind != ModelKind::Temporal) throw std::invalid_argument("stylize: a temporal model is needed");
  const size_t rows = clips.features.size() / c.features;
  if (label_weights.size() != rows * c.labels) throw std::invalid_argument("stylize: one row of label weights per frame is needed");
  if (gains.size() != rows) throw std::invalid_argument("stylize: one gain per frame is needed");
  nn::Backend& b = model_.backend();
  const auto table = upload(clips);
  const std::vector<Piece> pieces = pieces_of(clips, kTemporalClip);
  const uint32_t most = std::max(1u, max_chunk_ / kTemporalClip);
  Plans<StylizePlan> plans;
  return stylize_pieces(clips, pieces, c.features, most, gains, [&](size_t done, uint32_t count, std::vector<uint32_t>& refs) {
    const uint32_t size = plan_size(count, most);
    StylizePlan& plan = stylize_plan(plans, table->features, size);
    refs.resize(size_t(size) * kTemporalClip * 3, 0);
    std::vector<float> step_labels(size_t(size) * kTemporalSteps * c.labels, 0.0f);
    for (uint32_t p = 0; p < count; ++p)
      for (uint32_t s = 0; s < kTemporalSteps; ++s) {
        const Piece& piece = pieces[done + p];
        const uint32_t middle = std::min(piece.start + s * kTemporalStride + kTemporalStride / 2, piece.last);
        std::copy_n(label_weights.data() + size_t(middle) * c.labels, c.labels,
                    step_labels.data() + (size_t(p) * kTemporalSteps + s) * c.labels);
      }
    b.write_indices(plan.frames, refs);
    b.write(plan.labels, step_labels);
    b.run(plan.plan);
    return b.read(plan.decoder->output().unfold_rows(kTemporalStride).row_range(0, count * kTemporalClip));
  });
}

Generator::CodePlan& Generator::code_plan(Plans<CodePlan>& plans, const nn::Tensor& table, uint32_t clips,
                                          uint32_t frames) {
  auto& plan = plans[uint64_t(frames) << 32 | clips];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  const StyleCodeShapes shapes = style_code_shapes(model_.config());
  plan = std::make_unique<CodePlan>(b);
  plan->style = std::make_unique<StylePass>(b, model_.parameters(), shapes, clips, frames);
  plan->frames = plan->memory.alloc(clips * frames, 3, nn::HostAccess::Input);
  plan->clip_frames = plan->memory.alloc(clips * frames, model_.config().features);
  b.begin_plan();
  b.upload(plan->frames);
  b.gather_windows(table, plan->frames, 1, plan->clip_frames);
  plan->style->record_forward(plan->clip_frames);
  plan->plan = plan->memory.end_plan();
  return *plan;
}

Generator::CodedPlan& Generator::coded_plan(Plans<CodedPlan>& plans, const nn::Tensor& table, uint32_t clips,
                                            uint32_t frames) {
  auto& plan = plans[uint64_t(frames) << 32 | clips];
  if (plan) return *plan;
  nn::Backend& b = model_.backend();
  const ModelConfig& c = model_.config();
  const StyleCodeShapes shapes = style_code_shapes(c);
  plan = std::make_unique<CodedPlan>(b);
  plan->content = std::make_unique<ContentPass>(b, model_.parameters(), shapes, clips, frames, c.adain_epsilon);
  plan->decoder = std::make_unique<DecoderPass>(b, model_.parameters(), shapes, clips, frames);
  plan->frames = plan->memory.alloc(clips * frames, 3, nn::HostAccess::Input);
  plan->codes = plan->memory.alloc(clips, shapes.code, nn::HostAccess::Input);
  plan->clip_frames = plan->memory.alloc(clips * frames, c.features);
  b.begin_plan();
  b.upload(plan->frames);
  b.upload(plan->codes);
  b.gather_windows(table, plan->frames, 1, plan->clip_frames);
  plan->content->record_forward(plan->clip_frames);
  plan->decoder->record_forward(plan->content->steps(), plan->codes, plan->clip_frames);
  plan->plan = plan->memory.end_plan();
  return *plan;
}

std::vector<float> Generator::style_codes(const Clips& clips) {
  const ModelConfig& c = model_.config();
  if (c.kind != ModelKind::StyleCode) throw std::invalid_argument("style_codes: a style-code model is needed");
  const uint32_t C = style_code_shapes(c).code;
  nn::Backend& b = model_.backend();
  const auto table = upload(clips);
  const std::vector<Piece> pieces = pieces_of(clips, kStyleCodeClip, kStyleCodeStride);
  std::vector<double> sums(clips.frames.size() * C, 0.0);
  std::vector<uint32_t> counts(clips.frames.size(), 0);
  const uint32_t most = std::max(1u, max_chunk_ / kStyleCodeClip);
  Plans<CodePlan> plans;
  for (size_t done = 0; done < pieces.size();) {
    const uint32_t count = run_of_pieces(pieces, done, most), size = plan_size(count, most), length = pieces[done].length;
    CodePlan& plan = code_plan(plans, table->features, size, length);
    std::vector<uint32_t> refs = piece_references(pieces, done, count);
    refs.resize(size_t(size) * length * 3, 0);
    b.write_indices(plan.frames, refs);
    b.run(plan.plan);
    const std::vector<float> out = b.read(plan.style->code().row_range(0, count));
    for (uint32_t p = 0; p < count; ++p) {
      const uint32_t k = pieces[done + p].clip;
      for (uint32_t i = 0; i < C; ++i) sums[size_t(k) * C + i] += out[size_t(p) * C + i];
      ++counts[k];
    }
    done += count;
  }
  std::vector<float> codes(sums.size(), 0.0f);
  for (size_t k = 0; k < clips.frames.size(); ++k)
    for (uint32_t i = 0; i < C; ++i) codes[k * C + i] = counts[k] ? float(sums[k * C + i] / counts[k]) : 0.0f;
  return codes;
}

std::vector<float> Generator::stylize_with_codes(const Clips& clips, const std::vector<float>& frame_codes,
                                                const std::vector<float>& gains) {
  const ModelConfig& c = model_.config();
  if (c.kind != ModelKind::StyleCode) throw std::invalid_argument("stylize_with_codes: a style-code model is needed");
  const uint32_t C = style_code_shapes(c).code;
  const size_t rows = clips.features.size() / c.features;
  if (frame_codes.size() != rows * C) throw std::invalid_argument("stylize_with_codes: one code per frame is needed");
  if (gains.size() != rows) throw std::invalid_argument("stylize_with_codes: one gain per frame is needed");
  nn::Backend& b = model_.backend();
  const auto table = upload(clips);
  const std::vector<Piece> pieces = pieces_of(clips, kStyleCodeClip, kStyleCodeStride);
  const uint32_t most = std::max(1u, max_chunk_ / kStyleCodeClip);
  Plans<CodedPlan> plans;
  return stylize_pieces(clips, pieces, c.features, most, gains, [&](size_t done, uint32_t count, std::vector<uint32_t>& refs) {
    const uint32_t size = plan_size(count, most), length = pieces[done].length;
    CodedPlan& plan = coded_plan(plans, table->features, size, length);
    refs.resize(size_t(size) * length * 3, 0);
    std::vector<float> codes(size_t(size) * C, 0.0f);
    for (uint32_t p = 0; p < count; ++p) {  // each piece takes its middle frame's code
      const Piece& piece = pieces[done + p];
      const uint32_t middle = std::min(piece.start + length / 2, piece.last);
      std::copy_n(frame_codes.data() + size_t(middle) * C, C, codes.data() + size_t(p) * C);
    }
    b.write_indices(plan.frames, refs);
    b.write(plan.codes, codes);
    b.run(plan.plan);
    std::vector<float> change = b.read(plan.decoder->change().row_range(0, count * length));
    scale_change_to_features(c, change);  // in the clip's own units, added to its frames
    return change;
  });
}

}  // namespace emovae::model
