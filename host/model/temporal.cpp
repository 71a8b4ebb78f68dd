#include "host/model/temporal.h"

#include "host/model/critic_term.h"

#include <stdexcept>

namespace emovae::model {

MlpShape temporal_encoder_shape(const ModelConfig& c) {
  const uint32_t h = c.hidden.at(0);
  MlpShape s{"content", 1, {c.window_width(), h, h, c.latent}, nn::Activation::None};
  s.folds = {1, 2, 2};  // frames -> pairs of frames -> content steps of kTemporalStride frames
  return s;
}

uint32_t temporal_decoder_inputs(const ModelConfig& c) { return c.latent + c.labels + kTemporalStride * c.features; }

MlpShape temporal_decoder_shape(const ModelConfig& c) {
  const uint32_t h = c.hidden.at(0);
  // The last layer writes kTemporalStride frames of change per step: its output, unfolded, is
  // a change per frame (a residual decoder's range is not tanh's).
  return MlpShape{"decoder", 1, {temporal_decoder_inputs(c), h, h, kTemporalStride * c.features}, nn::Activation::None};
}

void record_step_frames(nn::Backend& b, const ModelConfig& c, const nn::Tensor& frames, const nn::Tensor& decoder_input) {
  const nn::Tensor steps = frames.fold_rows(kTemporalStride);
  b.add_scaled(steps, steps, 0.0f, decoder_input.col_range(c.latent + c.labels, kTemporalStride * c.features));  // a copy
}

std::string temporal_problem(const ModelConfig& c) {
  if (c.hidden.size() != 1) return "a temporal model has one hidden size (its channels), not " + std::to_string(c.hidden.size());
  // Folded and unfolded rows are views: their rows must lie back to back, in whole vec4 texels.
  if (c.hidden[0] % 4 != 0 || c.features % 4 != 0)
    return "a temporal model needs channels and features per frame in multiples of 4 (channels " +
           std::to_string(c.hidden[0]) + ", features " + std::to_string(c.features) + ")";
  if (!c.residual) return "a temporal model adds a change to the clip it is given (residual)";
  if (c.window == 0 || c.window % 2 == 0) return "a temporal model's window must be an odd count of frames";
  return c.critic_problem();
}

InstanceNorm::InstanceNorm(nn::Backend& backend, uint32_t channels, float epsilon)
    : backend_(backend), epsilon_(epsilon), memory_(backend) {
  static_assert(kTemporalSteps % 2 == 0, "rows of +1 and -1 in equal numbers");
  unit_ = memory_.alloc(kTemporalSteps, channels);
  d_unit_ = memory_.alloc(kTemporalSteps, channels);
  std::vector<float> unit(size_t(kTemporalSteps) * channels);
  for (uint32_t r = 0; r < kTemporalSteps; ++r)
    for (uint32_t c = 0; c < channels; ++c) unit[size_t(r) * channels + c] = r % 2 ? -1.0f : 1.0f;
  backend.write(unit_, unit);
}

void InstanceNorm::record(const nn::Tensor& codes, const nn::Tensor& out) const {
  for (uint32_t first = 0; first < codes.rows; first += kTemporalSteps)
    backend_.adain(codes.row_range(first, kTemporalSteps), unit_, 1.0f, epsilon_, out.row_range(first, kTemporalSteps));
}

void InstanceNorm::record_backward(const nn::Tensor& codes, const nn::Tensor& d_out, const nn::Tensor& d_codes) const {
  for (uint32_t first = 0; first < codes.rows; first += kTemporalSteps)
    backend_.adain_backward(codes.row_range(first, kTemporalSteps), unit_, 1.0f, epsilon_,
                            d_out.row_range(first, kTemporalSteps), d_codes.row_range(first, kTemporalSteps), d_unit_);
}

void record_frame_differences(nn::Backend& b, const nn::Tensor& changes, const nn::Tensor& differences) {
  constexpr uint32_t span = kTemporalClip - 1;
  for (uint32_t k = 0; k < changes.rows / kTemporalClip; ++k)
    b.add_scaled(changes.row_range(k * kTemporalClip + 1, span), changes.row_range(k * kTemporalClip, span), -1.0f,
                 differences.row_range(k * span, span));
}

void record_frame_differences_backward(nn::Backend& b, const nn::Tensor& d_differences, const nn::Tensor& d_changes) {
  constexpr uint32_t span = kTemporalClip - 1;
  for (uint32_t k = 0; k < d_changes.rows / kTemporalClip; ++k) {
    const nn::Tensor later = d_changes.row_range(k * kTemporalClip + 1, span), earlier = d_changes.row_range(k * kTemporalClip, span);
    const nn::Tensor d = d_differences.row_range(k * span, span);
    b.add_scaled(later, d, 1.0f, later);
    b.add_scaled(earlier, d, -1.0f, earlier);
  }
}

TemporalStep::TemporalStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring)
    : model_(model), clips_(batch / kTemporalClip), table_(table), ring_(loss_ring), memory_(model.backend()) {
  const ModelConfig& c = model.config();
  nn::Backend& b = model.backend();
  if (c.kind != ModelKind::Temporal) throw std::invalid_argument("a temporal step needs a temporal model");
  if (const std::string problem = temporal_problem(c); !problem.empty()) throw std::invalid_argument(problem);
  if (batch == 0 || batch % kTemporalClip != 0)
    throw std::invalid_argument("a temporal step takes whole clips of " + std::to_string(kTemporalClip) + " frames, not " +
                                std::to_string(batch) + " frames");
  if (table.cols != c.features)
    throw std::invalid_argument("the data table has " + std::to_string(table.cols) + " features per frame, the model takes " +
                                std::to_string(c.features));
  if (loss_ring.cols != loss_names(c).size()) throw std::invalid_argument("the loss ring must have one column per loss term");
  const uint32_t R = batch, Q = clips_ * kTemporalSteps, F = c.features, D = c.latent;
  for (auto& in : inputs_) {
    in.frames = memory_.alloc(R, 3, nn::HostAccess::Input);
    in.decoder_labels = memory_.alloc(2 * Q, 1, nn::HostAccess::Input);
    in.mixed_targets = memory_.alloc(R, 3, nn::HostAccess::Input);
    in.mixed_weights = memory_.alloc(R, 1, nn::HostAccess::Input);
    in.control = memory_.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  }
  cycle_gradients_ = std::make_unique<ParameterSet>(b, model.parameters().specs());
  encoder_ = std::make_unique<Mlp>(b, model.parameters(), model.encoder_shape(), R);
  decoder_ = std::make_unique<Mlp>(b, model.parameters(), model.decoder_shape(), 2 * Q);
  cycle_encoder_ = std::make_unique<Mlp>(b, model.parameters(), model.encoder_shape(), R, cycle_gradients_.get());
  cycle_decoder_ = std::make_unique<Mlp>(b, model.parameters(), model.decoder_shape(), Q, cycle_gradients_.get());
  norm_ = std::make_unique<InstanceNorm>(b, D, c.adain_epsilon);
  // The way back reads the stylised clips as its table: row r of clip k sees clip k's rows only.
  cycle_index_ = memory_.alloc(R, 3);
  std::vector<uint32_t> index;
  for (uint32_t r = 0; r < R; ++r) {
    const uint32_t first = r / kTemporalClip * kTemporalClip;
    index.insert(index.end(), {r, first, first + kTemporalClip - 1});
  }
  b.write_indices(cycle_index_, index);
  encoder_input_ = memory_.alloc(R, c.window_width());
  clip_frames_ = memory_.alloc(R, F);
  decoder_input_ = memory_.alloc(2 * Q, temporal_decoder_inputs(c));
  d_decoder_input_ = memory_.alloc(2 * Q, temporal_decoder_inputs(c));
  d_codes_ = memory_.alloc(Q, D);
  zero_codes_ = memory_.alloc(Q, D);
  d_output_ = memory_.alloc(2 * Q, kTemporalStride * F);
  zeros_ = memory_.alloc(1, F);
  targets_ = memory_.alloc(R, F);
  residual_targets_ = memory_.alloc(R, F);
  stylised_ = memory_.alloc(R, F);
  sq_rows_ = memory_.alloc(2 * R, 1);
  cycle_input_ = memory_.alloc(R, c.window_width());
  cycle_decoder_input_ = memory_.alloc(Q, temporal_decoder_inputs(c));
  d_cycle_decoder_input_ = memory_.alloc(Q, temporal_decoder_inputs(c));
  d_cycle_codes_ = memory_.alloc(Q, D);
  cycle_targets_ = memory_.alloc(R, F);
  d_cycle_output_ = memory_.alloc(Q, kTemporalStride * F);
  cycle_sq_ = memory_.alloc(R, 1);
  differences_ = memory_.alloc(clips_ * (kTemporalClip - 1), F);
  d_differences_ = memory_.alloc(clips_ * (kTemporalClip - 1), F);
  smooth_sq_ = memory_.alloc(clips_ * (kTemporalClip - 1), 1);
  losses_ = memory_.alloc(uint32_t(loss_names(c).size()), 1);
  if (c.has_critic()) critic_ = std::make_unique<CriticTerm>(model, clips_, memory_, inputs_);  // each clip is one window
  record(0);
  record(1);
}

TemporalStep::~TemporalStep() = default;

void TemporalStep::record(int set) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const StepInputs& in = inputs_[set];
  const uint32_t C = clips_, R = C * kTemporalClip, Q = C * kTemporalSteps, F = c.features, D = c.latent, L = c.labels;
  const uint32_t span = kTemporalClip - 1;  // frame-to-frame differences per clip
  const nn::Tensor& frames = clip_frames_;
  const nn::Tensor change = decoder_->output().unfold_rows(kTemporalStride), d_change = d_output_.unfold_rows(kTemporalStride);
  const nn::Tensor own = change.row_range(0, R), styled = change.row_range(R, R);
  const nn::Tensor d_own = d_change.row_range(0, R), d_styled = d_change.row_range(R, R);
  const float mean_scale = 1.0f / float(R * F);

  b.begin_plan();
  for (const nn::Tensor* t : {&in.frames, &in.decoder_labels, &in.mixed_targets, &in.mixed_weights, &in.control,
                              &in.real_frames, &in.critic_labels, &in.critic_control})
    if (t->valid()) b.upload(*t);
  b.gather_windows(table_, in.frames, c.window, encoder_input_);
  b.gather_windows(table_, in.frames, 1, clip_frames_);
  b.gather_windows(table_, in.mixed_targets, 1, targets_);
  b.add_scaled(targets_, frames, -1.0f, residual_targets_);  // the aligned take's change to the clip
  encoder_->record_forward(encoder_input_);
  // The same content steps, decoded with the clip's own style and with the batch's.
  for (uint32_t block = 0; block < 2; ++block) {
    norm_->record(encoder_->output(), decoder_input_.row_range(block * Q, Q).col_range(0, D));
    record_step_frames(b, c, frames, decoder_input_.row_range(block * Q, Q));
  }
  b.onehot(in.decoder_labels, decoder_input_.col_range(D, L));
  decoder_->record_forward(decoder_input_);

  // Its own style: no change. The batch's: the aligned take's change where there is one.
  b.mse(own, zeros_, nullptr, mean_scale, false, d_own, sq_rows_.row_range(0, R));
  b.mse(styled, residual_targets_, &in.mixed_weights, mean_scale, false, d_styled, sq_rows_.row_range(R, R));
  b.segment_sums(sq_rows_, R, mean_scale, losses_.row_range(0, 2));
  b.add_scaled(frames, styled, 1.0f, stylised_);

  // Smoothness: each stylised clip's change from frame to frame.
  const float smooth_scale = 1.0f / float(C * span * F);
  record_frame_differences(b, styled, differences_);
  b.mse(differences_, zeros_, nullptr, c.smooth_weight * smooth_scale, false, d_differences_, smooth_sq_);
  b.segment_sums(smooth_sq_, C * span, smooth_scale, losses_.row_range(3, 1));
  record_frame_differences_backward(b, d_differences_, d_styled);

  if (critic_) {
    // The stylised clips scored against the batch's style (each clip is one window); the
    // gradient joins the stylised change's. An adversarial critic also learns, as in TrainingStep.
    b.add_scaled(frames, styled, 1.0f, critic_->candidate_frames().row_range(0, R));
    critic_->record_real_windows(in, table_);
    critic_->record(in, critic_->input(), in.decoder_labels.row_range(Q, C),  // every row there holds the batch's style
                    losses_.row_range(4, 1), losses_.row_range(5, 1));
    b.add_scaled(d_styled, critic_->d_candidate(), 1.0f, d_styled);
  }

  // The way back: the stylised clips, encoded, decoded with their own style, give the clips.
  b.gather_windows(stylised_, cycle_index_, c.window, cycle_input_);
  b.add_scaled(frames, stylised_, -1.0f, cycle_targets_);
  cycle_encoder_->record_forward(cycle_input_);
  norm_->record(cycle_encoder_->output(), cycle_decoder_input_.col_range(0, D));
  b.onehot(in.decoder_labels.row_range(0, Q), cycle_decoder_input_.col_range(D, L));
  record_step_frames(b, c, stylised_, cycle_decoder_input_);
  cycle_decoder_->record_forward(cycle_decoder_input_);
  b.mse(cycle_decoder_->output().unfold_rows(kTemporalStride), cycle_targets_, nullptr, c.cycle_weight * mean_scale, false,
        d_cycle_output_.unfold_rows(kTemporalStride), cycle_sq_);
  b.segment_sums(cycle_sq_, R, mean_scale, losses_.row_range(2, 1));
  b.store_in_slot(losses_, in.control, ring_);

  // Backward: the first pass into the model's gradients, the way back into its own set.
  decoder_->record_backward(decoder_input_, d_output_, &d_decoder_input_);
  b.add_scaled(zero_codes_, zero_codes_, 1.0f, d_codes_);  // instance norm's backward adds into it
  for (uint32_t block = 0; block < 2; ++block)
    norm_->record_backward(encoder_->output(), d_decoder_input_.row_range(block * Q, Q).col_range(0, D), d_codes_);
  encoder_->record_backward(encoder_input_, d_codes_, nullptr);
  cycle_decoder_->record_backward(cycle_decoder_input_, d_cycle_output_, &d_cycle_decoder_input_);
  b.add_scaled(zero_codes_, zero_codes_, 1.0f, d_cycle_codes_);
  norm_->record_backward(cycle_encoder_->output(), d_cycle_decoder_input_.col_range(0, D), d_cycle_codes_);
  cycle_encoder_->record_backward(cycle_input_, d_cycle_codes_, nullptr);
  const ParameterSet& p = model_.parameters();
  b.add_scaled(p.flat_gradients(), cycle_gradients_->flat_gradients(), 1.0f, p.flat_gradients());
  b.adam(p.flat_values(), p.flat_gradients(), p.flat_m(), p.flat_v(), in.control, {});
  if (critic_) critic_->record_update(in);
  plans_[set] = memory_.end_plan();
}

}  // namespace emovae::model
