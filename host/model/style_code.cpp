#include "host/model/style_code.h"

#include <stdexcept>

namespace emovae::model {
namespace {
constexpr const char* kHeadWeight = "style.head.weight";
constexpr const char* kHeadBias = "style.head.bias";
constexpr const char* kAdainWeight = "decoder.adain.weight";
constexpr const char* kAdainBias = "decoder.adain.bias";
}  // namespace

// The pilot's sizes: kernels 5 around a frame, 4 with stride 2 to halve time (padding 1 keeps
// it exactly half), 3 in the decoder between its upsamplings.
StyleCodeShapes style_code_shapes(const ModelConfig& c) {
  const uint32_t C = c.hidden.at(0), F = c.features;
  StyleCodeShapes s;
  s.channels = C;
  s.code = c.latent;
  s.scales = c.change_scales;
  s.labels = c.labels;
  s.content = {"content", F, {{C, {5, 1, 2}}, {C, {4, 2, 1}}, {C, {4, 2, 1}}}};
  s.style = {"style", F, {{C, {5, 2, 2}}, {C, {5, 2, 2}}, {s.code, {5, 1, 2}}}};
  s.decoder = {"decoder", C, {{C, {3, 1, 1}}, {C, {3, 1, 1}, true}, {F, {5, 1, 2}, true}}};
  return s;
}

std::vector<ParameterSpec> style_code_parameters(const ModelConfig& c) {
  const StyleCodeShapes s = style_code_shapes(c);
  std::vector<ParameterSpec> specs;
  for (const ConvShape* shape : {&s.content, &s.style, &s.decoder})
    for (const ParameterSpec& spec : conv_parameters(*shape)) specs.push_back(spec);
  specs.push_back({kHeadWeight, 1, s.labels, s.code, s.code});
  specs.push_back({kHeadBias, 1, 1, s.labels, s.code});
  specs.push_back({kAdainWeight, 1, 2 * s.channels, s.code, s.code});
  specs.push_back({kAdainBias, 1, 1, 2 * s.channels, s.code});
  return specs;
}

std::string style_code_problem(const ModelConfig& c) {
  if (c.hidden.size() != 1 || c.hidden[0] == 0)
    return "a style-code model has one hidden size (its channels), not " + std::to_string(c.hidden.size());
  if (c.latent == 0) return "a style-code model's code (latent) needs at least one value";
  if (c.labels < 2) return "a style-code model needs at least two styles, got " + std::to_string(c.labels);
  if (!c.residual) return "a style-code model adds a change to the clip it is given (residual)";
  if (!(c.adain_epsilon > 0)) return "a style-code model's instance normalisation needs a positive epsilon";
  return c.critic_problem();
}

std::vector<float> standardized_features(const ModelConfig& c, std::vector<float> frames) {
  const size_t F = c.feature_spreads.size();
  if (F == 0) return frames;
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = (frames[i] - c.feature_means[i % F]) / c.feature_spreads[i % F];
  return frames;
}

void scale_change_to_features(const ModelConfig& c, std::vector<float>& change) {
  const size_t F = c.feature_spreads.size();
  if (F == 0) return;
  for (size_t i = 0; i < change.size(); ++i) change[i] *= c.feature_spreads[i % F];
}

ConvShape style_critic_shape(const ModelConfig& c) {
  const uint32_t C = c.hidden.at(0);
  return {"critic", 2 * c.features, {{C, {5, 1, 2}}, {C, {4, 2, 1}}, {C, {4, 2, 1}}, {c.labels, {3, 1, 1}}}};
}

CriticPass::CriticPass(nn::Backend& backend, const ParameterSet& critic, const ModelConfig& config, uint32_t clips,
                       uint32_t frames, const ParameterSet* gradients)
    : backend_(backend),
      conv_(backend, critic, style_critic_shape(config), clips, frames, gradients),
      frames_(frames),
      features_(config.features),
      memory_(backend) {
  input_ = memory_.alloc(clips * frames, 2 * features_);
  d_input_ = memory_.alloc(clips * frames, 2 * features_);
  u_input_ = memory_.alloc(clips * frames, 2 * features_);
}

void CriticPass::record_forward(const nn::Tensor& frames) {
  const uint32_t F = features_;
  backend_.add_scaled(frames, frames, 0.0f, input_.col_range(0, F));  // a copy
  backend_.frame_differences(frames, frames_, kCriticDifferenceScale, input_.col_range(F, F));
  conv_.record_forward(input_);
}

void CriticPass::record_backward(const nn::Tensor& d_scores, const nn::Tensor* d_frames, bool parameter_gradients) {
  const uint32_t F = features_;
  conv_.record_backward(d_scores, d_frames ? &d_input_ : nullptr, parameter_gradients);
  if (!d_frames) return;
  backend_.frame_differences_backward(d_input_.col_range(F, F), frames_, kCriticDifferenceScale, *d_frames);
  backend_.add_scaled(*d_frames, d_input_.col_range(0, F), 1.0f, *d_frames);
}

void CriticPass::record_penalty_backward(const nn::Tensor& seed, const nn::Tensor& u_frames, const ParameterSet& into) {
  const uint32_t F = features_;
  // The adjoint of d_frames = d_input's features + the differences' backward of the rest.
  backend_.add_scaled(u_frames, u_frames, 0.0f, u_input_.col_range(0, F));
  backend_.frame_differences(u_frames, frames_, kCriticDifferenceScale, u_input_.col_range(F, F));
  conv_.record_penalty_backward(seed, u_input_, into);
}

ContentPass::ContentPass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes,
                         uint32_t clips, uint32_t frames, float epsilon, const ParameterSet* gradients)
    : backend_(backend), conv_(backend, parameters, shapes.content, clips, frames, gradients), epsilon_(epsilon),
      memory_(backend) {
  steps_ = memory_.alloc(conv_.output().rows, conv_.output().cols);
  d_conv_ = memory_.alloc(conv_.output().rows, conv_.output().cols);
}

void ContentPass::record_forward(const nn::Tensor& frames) {
  conv_.record_forward(frames);
  backend_.instance_norm(conv_.output(), steps_per_clip(), epsilon_, steps_);
}

void ContentPass::record_backward(const nn::Tensor& d_steps, const nn::Tensor* d_frames) {
  backend_.instance_norm_backward(conv_.output(), d_steps, steps_per_clip(), epsilon_, d_conv_);
  conv_.record_backward(d_conv_, d_frames);
}

StylePass::StylePass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes,
                     uint32_t clips, uint32_t frames, const ParameterSet* gradients)
    : backend_(backend),
      parameters_(parameters),
      gradients_(gradients ? *gradients : parameters),
      conv_(backend, parameters, shapes.style, clips, frames, gradients),
      memory_(backend) {
  code_ = memory_.alloc(clips, shapes.code);
  d_code_head_ = memory_.alloc(clips, shapes.code);
  logits_ = memory_.alloc(clips, shapes.labels);
  d_conv_ = memory_.alloc(conv_.output().rows, conv_.output().cols);
}

void StylePass::record_forward(const nn::Tensor& frames) {
  conv_.record_forward(frames);
  const uint32_t steps = conv_.output_frames();
  backend_.sum_rows(conv_.output(), steps, 1.0f / float(steps), code_);  // the mean over each clip's time
  backend_.linear(code_, parameters_.value(kHeadWeight), parameters_.value(kHeadBias), logits_, nn::Activation::None);
}

void StylePass::record_backward(const nn::Tensor& d_code, const nn::Tensor& d_logits, const nn::Tensor* d_frames) {
  backend_.linear_backward_params(d_logits, code_, gradients_.gradient(kHeadWeight), gradients_.gradient(kHeadBias));
  backend_.linear_backward_input(d_logits, parameters_.value(kHeadWeight), d_code_head_, nullptr);
  backend_.add_scaled(d_code, d_code_head_, 1.0f, d_code);
  const uint32_t steps = conv_.output_frames();
  backend_.repeat_rows(d_code, steps, 1.0f / float(steps), d_conv_);
  conv_.record_backward(d_conv_, d_frames);
}

DecoderPass::DecoderPass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes,
                         uint32_t clips, uint32_t frames, const ParameterSet* gradients)
    : backend_(backend),
      parameters_(parameters),
      gradients_(gradients ? *gradients : parameters),
      conv_(backend, parameters, shapes.decoder, clips, frames / kStyleCodeStride, gradients),
      steps_per_clip_(frames / kStyleCodeStride),
      memory_(backend) {
  if (frames % kStyleCodeStride || conv_.output_frames() != frames)
    throw std::invalid_argument("a style-code decoder writes clips of a multiple of " + std::to_string(kStyleCodeStride) +
                                " frames, not " + std::to_string(frames));
  const uint32_t C = shapes.channels, Q = clips * steps_per_clip_;
  scale_shift_ = memory_.alloc(clips, 2 * C);
  d_scale_shift_ = memory_.alloc(clips, 2 * C);
  modulated_ = memory_.alloc(Q, C);
  d_modulated_ = memory_.alloc(Q, C);
  output_ = memory_.alloc(clips * frames, shapes.decoder.outputs());
  if (shapes.scales.empty()) return;
  const uint32_t F = shapes.decoder.outputs();
  if (shapes.scales.size() != F)
    throw std::invalid_argument("a style-code decoder has " + std::to_string(F) + " features, its change scales " +
                                std::to_string(shapes.scales.size()));
  std::vector<float> mask(2 * F, 0.0f);  // scales 1 + (mask - 1), shifts 0
  for (uint32_t f = 0; f < F; ++f) mask[f] = shapes.scales[f] - 1.0f;
  mask_ = memory_.alloc(1, 2 * F);
  backend.write(mask_, mask);
  masked_ = memory_.alloc(clips * frames, F);
  d_change_ = memory_.alloc(clips * frames, F);
  d_mask_ = memory_.alloc(1, 2 * F);
}

void DecoderPass::record_forward(const nn::Tensor& steps, const nn::Tensor& code, const nn::Tensor& frames) {
  backend_.linear(code, parameters_.value(kAdainWeight), parameters_.value(kAdainBias), scale_shift_,
                  nn::Activation::None);
  backend_.clip_affine(steps, scale_shift_, steps_per_clip_, modulated_);
  conv_.record_forward(modulated_);
  if (mask_.valid()) backend_.clip_affine(conv_.output(), mask_, conv_.output().rows, masked_);
  backend_.add_scaled(frames, change(), 1.0f, output_);
}

void DecoderPass::record_backward(const nn::Tensor& steps, const nn::Tensor& code, const nn::Tensor& d_output,
                                  const nn::Tensor& d_steps, const nn::Tensor& d_code) {
  if (mask_.valid()) {
    backend_.clip_affine_backward(conv_.output(), mask_, d_output, conv_.output().rows, d_change_, d_mask_);
    conv_.record_backward(d_change_, &d_modulated_);
  } else {
    conv_.record_backward(d_output, &d_modulated_);
  }
  backend_.clip_affine_backward(steps, scale_shift_, d_modulated_, steps_per_clip_, d_steps,
                                d_scale_shift_);
  backend_.linear_backward_params(d_scale_shift_, code, gradients_.gradient(kAdainWeight),
                                  gradients_.gradient(kAdainBias));
  backend_.linear_backward_input(d_scale_shift_, parameters_.value(kAdainWeight), d_code, nullptr);
}

}  // namespace emovae::model

namespace emovae::model {

StyleCodeStep::StyleCodeStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring)
    : model_(model),
      clips_(batch / kStyleCodeClip),
      shapes_(style_code_shapes(model.config())),
      table_(table),
      ring_(loss_ring),
      memory_(model.backend()) {
  const ModelConfig& c = model.config();
  nn::Backend& b = model.backend();
  if (c.kind != ModelKind::StyleCode) throw std::invalid_argument("a style-code step needs a style-code model");
  if (batch == 0 || batch % kStyleCodeClip != 0)
    throw std::invalid_argument("a style-code step takes whole windows of " + std::to_string(kStyleCodeClip) +
                                " frames, not " + std::to_string(batch) + " frames");
  if (table.cols != c.features)
    throw std::invalid_argument("the data table has " + std::to_string(table.cols) + " features per frame, the model takes " +
                                std::to_string(c.features));
  if (loss_ring.cols != loss_names(c).size()) throw std::invalid_argument("the loss ring must have one column per loss term");
  const uint32_t N = clips_, T = kStyleCodeClip, R = N * T, F = c.features, C = shapes_.channels, L = c.labels;
  const bool adversary = c.has_style_adversary();
  penalised_ = adversary && c.penalty_gamma > 0;
  const uint32_t P = N * (T / kStyleCodeStride);  // the critic's patches of the B windows (as many of y's)
  for (auto& in : inputs_) {
    in.frames = memory_.alloc(2 * R, 3, nn::HostAccess::Input);
    in.encoder_labels = memory_.alloc(2 * N, 1, nn::HostAccess::Input);
    in.control = memory_.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
    if (!adversary) continue;
    in.critic_labels = memory_.alloc(2 * P, 1, nn::HostAccess::Input);  // B's style for every patch of B and y
    in.critic_control = memory_.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  }
  const ParameterSet& p = model.parameters();
  second_gradients_ = std::make_unique<ParameterSet>(b, p.specs());
  content_ = std::make_unique<ContentPass>(b, p, shapes_, N, T, c.adain_epsilon);
  style_ = std::make_unique<StylePass>(b, p, shapes_, 2 * N, T);
  decoder_ = std::make_unique<DecoderPass>(b, p, shapes_, 2 * N, T);
  content_y_ = std::make_unique<ContentPass>(b, p, shapes_, N, T, c.adain_epsilon, second_gradients_.get());
  style_y_ = std::make_unique<StylePass>(b, p, shapes_, N, T, second_gradients_.get());
  decoder_y_ = std::make_unique<DecoderPass>(b, p, shapes_, N, T, second_gradients_.get());
  if (adversary) {
    critic_ = std::make_unique<CriticPass>(b, *model.critic_parameters(), c, 2 * N, T);
    penalty_gradients_ = std::make_unique<ParameterSet>(b, model.critic_parameters()->specs());
    critic_frames_ = memory_.alloc(2 * R, F);
    d_scores_ = memory_.alloc(2 * P, L);
    score_rows_ = memory_.alloc(2 * P, 1);
    d_critic_frames_ = memory_.alloc(2 * R, F);
    zero_frames_ = memory_.alloc(R, F);
    u_frames_ = memory_.alloc(2 * R, F);
    penalty_sq_ = memory_.alloc(R, 1);
    zero_scores_ = memory_.alloc(P, L);  // zeros: the rows of d_scores a pass leaves out
    zero_loss_ = memory_.alloc(1, 1);
  }
  const uint32_t Q = content_->steps().rows;  // content steps of the A windows
  frames_ = memory_.alloc(2 * R, F);
  decoder_steps_ = memory_.alloc(2 * Q, C);
  decoder_frames_ = memory_.alloc(2 * R, F);
  d_decoder_steps_ = memory_.alloc(2 * Q, C);
  d_content_steps_ = memory_.alloc(Q, C);
  d_codes_ = memory_.alloc(2 * N, shapes_.code);
  d_logits_ = memory_.alloc(2 * N, L);
  ce_rows_ = memory_.alloc(2 * N, 1);
  sq_recon_ = memory_.alloc(R, 1);
  d_output_ = memory_.alloc(2 * R, F);
  d_content_y_ = memory_.alloc(Q, C);
  sq_content_ = memory_.alloc(Q, 1);
  d_code_y_ = memory_.alloc(N, shapes_.code);
  sq_code_y_ = memory_.alloc(N, 1);
  d_logits_y_ = memory_.alloc(N, L);
  ce_y_ = memory_.alloc(N, 1);
  d_code_back_ = memory_.alloc(N, shapes_.code);
  d_steps_back_ = memory_.alloc(Q, C);
  d_output_back_ = memory_.alloc(R, F);
  sq_cycle_ = memory_.alloc(R, 1);
  differences_ = memory_.alloc(R, F);
  zeros_ = memory_.alloc(1, F);
  d_differences_ = memory_.alloc(R, F);
  sq_smooth_ = memory_.alloc(R, 1);
  d_from_passes_ = memory_.alloc(R, F);
  losses_ = memory_.alloc(uint32_t(loss_names(c).size()), 1);
  for (int set = 0; set < 2; ++set) {
    plans_[set] = record(set, false);
    if (penalised_) penalty_plans_[set] = record(set, true);
  }
}

StyleCodeStep::~StyleCodeStep() = default;

// The critic over [B; y]: the model's term (its gradient joins y's), then the critic's own step.
void StyleCodeStep::record_adversary(const StepInputs& in, bool penalty) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const uint32_t N = clips_, R = N * kStyleCodeClip, P = in.critic_labels.rows / 2;
  const nn::Tensor y = decoder_->output().row_range(R, R), d_y = d_output_.row_range(R, R);
  const nn::Tensor real_scores = critic_->scores().row_range(0, P), fake_scores = critic_->scores().row_range(P, P);
  const nn::Tensor d_real = d_scores_.row_range(0, P), d_fake = d_scores_.row_range(P, P);
  const nn::Tensor real_labels = in.critic_labels.row_range(0, P), fake_labels = in.critic_labels.row_range(P, P);
  const nn::Tensor real_rows = score_rows_.row_range(0, P), fake_rows = score_rows_.row_range(P, P);
  const uint32_t adversary = 7, critic = 8, penalty_term = 9;  // loss rows (loss_names)
  b.add_scaled(frames_.row_range(R, R), frames_.row_range(R, R), 0.0f, critic_frames_.row_range(0, R));  // B, copied
  b.add_scaled(y, y, 0.0f, critic_frames_.row_range(R, R));
  critic_->record_forward(critic_frames_);
  // The model's term: minus the mean score of y in B's style, through the critic into y.
  b.add_scaled(zero_scores_, zero_scores_, 0.0f, d_real);  // zeros: B is data here
  b.score_loss(fake_scores, fake_labels, nn::ScoreLoss::Negated, c.critic_weight / float(P), d_fake, fake_rows);
  b.segment_sums(fake_rows, P, 1.0f / float(P), losses_.row_range(adversary, 1));
  critic_->record_backward(d_scores_, &d_critic_frames_, false);
  b.add_scaled(d_y, d_critic_frames_.row_range(R, R), 1.0f, d_y);
  // The critic's hinge: B real, y generated (as data), both in B's style.
  b.score_loss(real_scores, real_labels, nn::ScoreLoss::HingeReal, 1.0f / float(P), d_real, real_rows);
  b.score_loss(fake_scores, fake_labels, nn::ScoreLoss::HingeFake, 1.0f / float(P), d_fake, fake_rows);
  b.segment_sums(score_rows_, 2 * P, 1.0f / float(P), losses_.row_range(critic, 1));
  critic_->record_backward(d_scores_, nullptr, true);
  const ParameterSet& q = *model_.critic_parameters();
  if (penalty) {
    // R1 on B: kPenaltySteps (gamma / 2) times the mean over B's windows of |d sum(D(B)) / dB|^2.
    const float weight = float(kPenaltySteps) * c.penalty_gamma / 2.0f / float(N);
    b.score_loss(real_scores, real_labels, nn::ScoreLoss::Negated, -1.0f, d_real, real_rows);  // seed 1 at each label
    b.add_scaled(zero_scores_, zero_scores_, 0.0f, d_fake);
    critic_->record_backward(d_scores_, &d_critic_frames_, false);
    b.mse(d_critic_frames_.row_range(0, R), zero_frames_, nullptr, weight, false, u_frames_.row_range(0, R), penalty_sq_);
    b.segment_sums(penalty_sq_, R, weight, losses_.row_range(penalty_term, 1));
    b.add_scaled(zero_frames_, zero_frames_, 0.0f, u_frames_.row_range(R, R));
    critic_->record_penalty_backward(d_scores_, u_frames_, *penalty_gradients_);
    // The whole set is added: its bias gradients are never written (R1 does not depend on the
    // biases) and stay the zeros it was allocated with.
    b.add_scaled(q.flat_gradients(), penalty_gradients_->flat_gradients(), 1.0f, q.flat_gradients());
  } else {
    b.add_scaled(zero_loss_, zero_loss_, 0.0f, losses_.row_range(penalty_term, 1));
  }
}

nn::PlanId StyleCodeStep::record(int set, bool penalty) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const StepInputs& in = inputs_[set];
  const uint32_t N = clips_, T = kStyleCodeClip, R = N * T, F = c.features, C = shapes_.channels;
  const uint32_t Q = content_->steps().rows, D = N * (T - 1);
  const nn::Tensor A = frames_.row_range(0, R);
  const nn::Tensor codes = style_->code(), code_a = codes.row_range(0, N), code_b = codes.row_range(N, N);
  const nn::Tensor labels_b = in.encoder_labels.row_range(N, N);
  const nn::Tensor recon = decoder_->output().row_range(0, R), y = decoder_->output().row_range(R, R);
  const nn::Tensor d_recon = d_output_.row_range(0, R), d_y = d_output_.row_range(R, R);

  b.begin_plan();
  for (const nn::Tensor* t : {&in.frames, &in.encoder_labels, &in.control, &in.critic_labels, &in.critic_control})
    if (t->valid()) b.upload(*t);
  b.gather_windows(table_, in.frames, 1, frames_);
  // The first passes: A's content, A's and B's codes, A decoded with each of them.
  content_->record_forward(A);
  style_->record_forward(frames_);
  for (uint32_t block = 0; block < 2; ++block) {
    b.add_scaled(content_->steps(), content_->steps(), 0.0f, decoder_steps_.row_range(block * Q, Q));  // copies
    b.add_scaled(A, A, 0.0f, decoder_frames_.row_range(block * R, R));
  }
  decoder_->record_forward(decoder_steps_, codes, decoder_frames_);
  b.mse(recon, A, nullptr, 1.0f / float(R * F), false, d_recon, sq_recon_);
  b.segment_sums(sq_recon_, R, 1.0f / float(R * F), losses_.row_range(0, 1));
  b.cross_entropy(style_->logits(), in.encoder_labels, 0.1f / float(N), d_logits_, ce_rows_);
  b.segment_sums(ce_rows_, 2 * N, 0.1f / float(N), losses_.row_range(1, 1));

  // The second passes, through y: its code, its content, and the way back with A's code.
  style_y_->record_forward(y);
  const uint32_t K = shapes_.code;
  b.mse(style_y_->code(), code_b, nullptr, 1.0f / float(N * K), false, d_code_y_, sq_code_y_);
  b.segment_sums(sq_code_y_, N, 1.0f / float(N * K), losses_.row_range(2, 1));
  b.cross_entropy(style_y_->logits(), labels_b, 1.0f / float(N), d_logits_y_, ce_y_);
  b.segment_sums(ce_y_, N, 1.0f / float(N), losses_.row_range(3, 1));
  content_y_->record_forward(y);
  b.mse(content_y_->steps(), content_->steps(), nullptr, 1.0f / float(Q * C), false, d_content_y_, sq_content_);
  b.segment_sums(sq_content_, Q, 1.0f / float(Q * C), losses_.row_range(4, 1));
  decoder_y_->record_forward(content_y_->steps(), code_a, y);
  b.mse(decoder_y_->output(), A, nullptr, c.cycle_weight / float(R * F), false, d_output_back_, sq_cycle_);
  b.segment_sums(sq_cycle_, R, 1.0f / float(R * F), losses_.row_range(5, 1));

  // Smoothness of y's change: each frame's change minus the one before, within its window (each
  // window's first row 0).
  b.frame_differences(decoder_->change().row_range(R, R), T, 1.0f, differences_);
  b.mse(differences_, zeros_, nullptr, c.smooth_weight / float(D * F), false, d_differences_, sq_smooth_);
  b.segment_sums(sq_smooth_, R, 1.0f / float(D * F), losses_.row_range(6, 1));

  // Backward. y's gradient gathers the way back's (its frames are added there: d_output_back_
  // itself, and through its content steps), its code's and its change's smoothness.
  b.frame_differences_backward(d_differences_, T, 1.0f, d_y);
  b.add_scaled(d_y, d_output_back_, 1.0f, d_y);
  if (critic_) record_adversary(in, penalty);
  b.store_in_slot(losses_, in.control, ring_);
  decoder_y_->record_backward(content_y_->steps(), code_a, d_output_back_, d_steps_back_, d_code_back_);
  b.add_scaled(d_content_y_, d_steps_back_, 1.0f, d_content_y_);
  content_y_->record_backward(d_content_y_, &d_from_passes_);
  b.add_scaled(d_y, d_from_passes_, 1.0f, d_y);
  style_y_->record_backward(d_code_y_, d_logits_y_, &d_from_passes_);
  b.add_scaled(d_y, d_from_passes_, 1.0f, d_y);
  // The first passes: the decoder's two blocks into A's content steps (both read them) and the
  // codes; A's code also reached the way back.
  decoder_->record_backward(decoder_steps_, codes, d_output_, d_decoder_steps_, d_codes_);
  b.add_scaled(d_decoder_steps_.row_range(0, Q), d_decoder_steps_.row_range(Q, Q), 1.0f, d_content_steps_);
  b.add_scaled(d_codes_.row_range(0, N), d_code_back_, 1.0f, d_codes_.row_range(0, N));
  content_->record_backward(d_content_steps_, nullptr);
  style_->record_backward(d_codes_, d_logits_, nullptr);
  const ParameterSet& p = model_.parameters();
  b.add_scaled(p.flat_gradients(), second_gradients_->flat_gradients(), 1.0f, p.flat_gradients());
  b.adam(p.flat_values(), p.flat_gradients(), p.flat_m(), p.flat_v(), in.control, {});
  if (critic_) {
    const ParameterSet& q = *model_.critic_parameters();
    b.adam(q.flat_values(), q.flat_gradients(), q.flat_m(), q.flat_v(), in.critic_control, kCriticAdam);
  }
  return memory_.end_plan();
}

}  // namespace emovae::model
