#include "host/model/vae.h"

#include "host/model/critic.h"
#include "host/model/critic_term.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"

namespace emovae::model {
namespace {

std::vector<ParameterSpec> all_parameters(const MlpShape& encoder, const MlpShape& decoder) {
  auto specs = mlp_parameters(encoder);
  auto more = mlp_parameters(decoder);
  specs.insert(specs.end(), more.begin(), more.end());
  return specs;
}

}  // namespace

MlpShape style_vae_encoder_shape(const ModelConfig& c) {
  MlpShape s{c.kind == ModelKind::StyleVae ? "encoders" : "encoder", c.kind == ModelKind::StyleVae ? 2u : 1u, {}, nn::Activation::None};
  s.sizes.push_back(c.encoder_inputs());
  s.sizes.insert(s.sizes.end(), c.hidden.begin(), c.hidden.end());
  s.sizes.push_back(2 * c.latent);  // mu and log sigma^2
  return s;
}

MlpShape style_vae_decoder_shape(const ModelConfig& c) {
  // A residual decoder outputs a change to a frame, not a frame (its range is not tanh's).
  MlpShape s{"decoder", 1, {}, c.residual ? nn::Activation::None : nn::Activation::Tanh};
  s.sizes.push_back(c.decoder_inputs());
  s.sizes.insert(s.sizes.end(), c.hidden.rbegin(), c.hidden.rend());
  s.sizes.push_back(c.decoder_outputs());
  return s;
}

namespace {

// A temporal or style-code model's sizes checked before its shapes are made from them.
ModelConfig checked(ModelConfig c) {
  const std::string problem = c.kind == ModelKind::Temporal    ? temporal_problem(c)
                              : c.kind == ModelKind::StyleCode ? style_code_problem(c)
                                                               : "";
  if (!problem.empty()) throw std::invalid_argument(problem);
  return c;
}

// The stacks of fully connected layers of each kind (none in a style-code model: its networks
// are convolutions, model/style_code.h).
MlpShape encoder_of(const ModelConfig& c) {
  return c.kind == ModelKind::Temporal    ? temporal_encoder_shape(c)
         : c.kind == ModelKind::StyleCode ? MlpShape{}
                                          : style_vae_encoder_shape(c);
}
MlpShape decoder_of(const ModelConfig& c) {
  return c.kind == ModelKind::Temporal    ? temporal_decoder_shape(c)
         : c.kind == ModelKind::StyleCode ? MlpShape{}
                                          : style_vae_decoder_shape(c);
}

}  // namespace

Model::Model(nn::Backend& backend, ModelConfig config)
    : backend_(backend),
      config_(checked(std::move(config))),
      encoder_(encoder_of(config_)),
      decoder_(decoder_of(config_)),
      parameters_(backend, config_.kind == ModelKind::StyleCode ? style_code_parameters(config_)
                                                                : all_parameters(encoder_, decoder_)) {
  if (config_.has_critic()) critic_ = std::make_unique<ParameterSet>(backend, mlp_parameters(critic_shape(config_)));
  if (config_.has_style_adversary())
    critic_ = std::make_unique<ParameterSet>(backend, conv_parameters(style_critic_shape(config_)));
}

TrainingStep::TrainingStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring)
    : model_(model), batch_(batch), table_(table), ring_(loss_ring), memory_(model.backend()) {
  const ModelConfig& c = model.config();
  nn::Backend& b = model.backend();
  const uint32_t groups = model.encoder_groups();
  // Decoder rows: [z_content; z_style; z_mixed] (style VAE with a mixed term), [z_content;
  // z_style] (self), [z] (evaluator).
  decoder_rows_ = batch * (groups + (c.has_mixed_term() ? 1 : 0));
  if (table.cols != c.features)
    throw std::invalid_argument("the data table has " + std::to_string(table.cols) + " features per frame, the model takes " +
                                std::to_string(c.features));
  if (loss_ring.cols != loss_names(c).size())
    throw std::invalid_argument("the loss ring must have one column per loss term");
  if (const std::string problem = c.critic_problem(); !problem.empty()) throw std::invalid_argument(problem);
  for (auto& in : inputs_) {
    in.frames = memory_.alloc(groups * batch, 3, nn::HostAccess::Input);
    if (c.labels) {
      in.encoder_labels = memory_.alloc(groups * batch, 1, nn::HostAccess::Input);
      in.decoder_labels = memory_.alloc(decoder_rows_, 1, nn::HostAccess::Input);
    }
    if (c.has_mixed_term()) {
      in.mixed_targets = memory_.alloc(batch, 3, nn::HostAccess::Input);
      in.mixed_weights = memory_.alloc(batch, 1, nn::HostAccess::Input);
    }
    in.control = memory_.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  }
  encoder_ = std::make_unique<Mlp>(b, model.parameters(), model.encoder_shape(), batch);
  decoder_ = std::make_unique<Mlp>(b, model.parameters(), model.decoder_shape(), decoder_rows_);
  encoder_input_ = memory_.alloc(groups, batch, c.encoder_inputs());
  if (c.has_mixed_term()) mixed_target_ = memory_.alloc(batch, c.decoder_outputs());
  if (c.residual) {
    zeros_ = memory_.alloc(1, c.decoder_outputs());  // the own rows' target change: none
    if (c.has_mixed_term()) residual_target_ = memory_.alloc(batch, c.decoder_outputs());
  }
  stats_ = encoder_->output();
  d_stats_ = memory_.alloc(groups, batch, 2 * c.latent);
  eps_ = memory_.alloc(groups * batch, c.latent);
  kl_rows_ = memory_.alloc(groups * batch, 1);
  decoder_input_ = memory_.alloc(decoder_rows_, c.decoder_inputs());
  d_decoder_input_ = memory_.alloc(decoder_rows_, c.decoder_inputs());
  d_output_ = memory_.alloc(decoder_rows_, c.decoder_outputs());
  sq_rows_ = memory_.alloc(decoder_rows_, 1);
  losses_ = memory_.alloc(uint32_t(loss_names(c).size()), 1);  // zero: a step without windows has no critic term
  if (c.has_critic()) critic_windows_ = batch / kCriticWindow;
  if (critic_windows_ > 0) critic_ = std::make_unique<CriticTerm>(model, critic_windows_, memory_, inputs_);
  record(0);
  record(1);
}

TrainingStep::~TrainingStep() = default;

void TrainingStep::record(int set) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const StepInputs& in = inputs_[set];
  const uint32_t groups = model_.encoder_groups(), B = batch_, L = c.latent, width = c.decoder_outputs();
  const bool mixed = c.has_mixed_term();
  const nn::Tensor latents = decoder_input_.col_range(0, L);
  const nn::Tensor d_latents = d_decoder_input_.col_range(0, L);
  const nn::Tensor encoder_frames = encoder_input_.flatten_groups().col_range(0, width);

  b.begin_plan();
  for (const nn::Tensor* t : {&in.frames, &in.encoder_labels, &in.decoder_labels, &in.mixed_targets, &in.mixed_weights,
                              &in.control, &in.real_frames, &in.real_base_frames,
                              &in.critic_labels, &in.critic_control})
    if (t->valid()) b.upload(*t);
  b.gather_windows(table_, in.frames, c.window, encoder_frames);
  if (c.labels > 0) {
    b.onehot(in.encoder_labels, encoder_input_.flatten_groups().col_range(width, c.labels));
    b.onehot(in.decoder_labels, decoder_input_.col_range(L, c.labels));
  }
  if (mixed) b.gather_windows(table_, in.mixed_targets, c.window, mixed_target_);
  if (c.residual) {  // each decoder row is given the frames it changes: its own, or (mixed) the content's
    const nn::Tensor given = decoder_input_.col_range(L + c.labels, width);
    b.gather_windows(table_, in.frames, c.window, given.row_range(0, groups * B));
    if (mixed) {
      b.gather_windows(table_, in.frames.row_range(0, B), c.window, given.row_range(groups * B, B));
      b.add_scaled(mixed_target_, encoder_frames.row_range(0, B), -1.0f, residual_target_);
    }
  }
  encoder_->record_forward(encoder_input_);
  b.reparameterize(stats_.flatten_groups(), in.control, 0, eps_, latents.row_range(0, groups * B), kl_rows_);
  if (mixed)
    b.adain(latents.row_range(0, B), latents.row_range(B, B), c.alpha, c.adain_epsilon, latents.row_range(2 * B, B));
  decoder_->record_forward(decoder_input_);

  // Each block's MSE is a mean over B x window x features.
  const float mean_scale = 1.0f / float(B * width);
  const uint32_t own = groups * B;  // rows that reconstruct their own encoder input
  const bool tanh = !c.residual;
  b.mse(decoder_->output().row_range(0, own), c.residual ? zeros_ : encoder_frames, nullptr, mean_scale, tanh,
        d_output_.row_range(0, own), sq_rows_.row_range(0, own));
  if (mixed)
    b.mse(decoder_->output().row_range(own, B), c.residual ? residual_target_ : mixed_target_, &in.mixed_weights,
          mean_scale, tanh, d_output_.row_range(own, B), sq_rows_.row_range(own, B));
  const uint32_t blocks = decoder_rows_ / B;
  b.segment_sums(sq_rows_, B, mean_scale, losses_.row_range(0, blocks));
  b.segment_sums(kl_rows_, B, 1.0f / float(B), losses_.row_range(blocks, groups));
  if (critic_) {
    // The windows' generated frames (content + change) or their change, scored by the critic
    // against the batch's style; its gradient joins the mixed rows' reconstruction gradient (the
    // change's, either way).
    const uint32_t frames = critic_windows_ * kCriticWindow;
    const nn::Tensor change = decoder_->output().row_range(own, frames);
    if (c.critic_reads_frames())
      b.add_scaled(encoder_frames.row_range(0, frames), change, 1.0f, critic_->candidate_frames().row_range(0, frames));
    if (c.critic_input == CriticInput::Pairs)  // what the generated frames stand for
      b.gather_windows(table_, in.frames.row_range(0, frames), 1, critic_->normal_frames().row_range(0, frames));
    critic_->record_real_windows(in, table_);
    critic_->record(in, c.critic_reads_frames() ? critic_->input() : change, in.decoder_labels.row_range(own, critic_windows_),
                    losses_.row_range(blocks + groups, 1), losses_.row_range(blocks + groups + (c.has_adversary() ? 1 : 0), 1));
    const nn::Tensor d_mixed = d_output_.row_range(own, frames);
    b.add_scaled(d_mixed, critic_->d_candidate(), 1.0f, d_mixed);
  }
  b.store_in_slot(losses_, in.control, ring_);

  decoder_->record_backward(decoder_input_, d_output_, &d_decoder_input_);
  if (mixed)  // the mixed latents' gradient flows into both encoders' latents
    b.adain_backward(latents.row_range(0, B), latents.row_range(B, B), c.alpha, c.adain_epsilon,
                     d_latents.row_range(2 * B, B), d_latents.row_range(0, B), d_latents.row_range(B, B));
  b.reparameterize_backward(stats_.flatten_groups(), eps_, d_latents.row_range(0, groups * B), c.beta / float(B),
                            d_stats_.flatten_groups());
  encoder_->record_backward(encoder_input_, d_stats_, nullptr);
  const ParameterSet& p = model_.parameters();
  b.adam(p.flat_values(), p.flat_gradients(), p.flat_m(), p.flat_v(), in.control, {});
  if (critic_) critic_->record_update(in);  // a batch too small for a window leaves the critic as it is
  plans_[set] = memory_.end_plan();
}

std::unique_ptr<Step> make_training_step(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring) {
  if (model.config().kind == ModelKind::Temporal) return std::make_unique<TemporalStep>(model, batch, table, loss_ring);
  if (model.config().kind == ModelKind::StyleCode) return std::make_unique<StyleCodeStep>(model, batch, table, loss_ring);
  return std::make_unique<TrainingStep>(model, batch, table, loss_ring);
}

std::vector<std::string> loss_names(const ModelConfig& c) {
  if (c.kind == ModelKind::Evaluator) return {"recon", "kl"};
  if (c.kind == ModelKind::StyleCode) {
    std::vector<std::string> names{"recon", "classify", "style_code", "style_class", "content", "cycle", "smooth"};
    if (c.has_style_adversary()) names.insert(names.end(), {"adversary", "critic", "penalty"});
    return names;
  }
  if (c.kind == ModelKind::Temporal) {
    std::vector<std::string> names{"recon", "transfer", "cycle", "smooth"};
    if (c.has_critic()) names.push_back("critic");
    if (c.has_adversary()) names.push_back("adversary");
    return names;
  }
  if (!c.has_mixed_term()) return {"recon_content", "recon_style", "kl_content", "kl_style"};
  std::vector<std::string> names{"recon_content", "recon_style", "recon_mixed", "kl_content", "kl_style"};
  if (c.has_critic()) names.push_back("critic");
  if (c.has_adversary()) names.push_back("adversary");
  return names;
}

float total_loss(const ModelConfig& config, const std::vector<float>& terms) {
  const auto names = loss_names(config);
  float total = 0;
  for (size_t i = 0; i < terms.size() && i < names.size(); ++i) {
    // The adversary's error is the critic's loss, not the model's.
    const float weight = names[i].rfind("kl", 0) == 0 ? config.beta
                         : names[i] == "critic"       ? (config.has_style_adversary() ? 0.0f : config.critic_weight)
                         : names[i] == "cycle"        ? config.cycle_weight
                         : names[i] == "smooth"       ? config.smooth_weight
                         : names[i] == "adversary"    ? (config.has_style_adversary() ? config.critic_weight : 0.0f)
                         : names[i] == "penalty"      ? 0.0f
                                                      : 1.0f;
    total += weight * terms[i];
  }
  return total;
}

}  // namespace emovae::model
