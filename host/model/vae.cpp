#include "host/model/vae.h"

namespace emovae::model {
namespace {

std::vector<ParameterSpec> all_parameters(const MlpShape& encoder, const MlpShape& decoder) {
  auto specs = mlp_parameters(encoder);
  auto more = mlp_parameters(decoder);
  specs.insert(specs.end(), more.begin(), more.end());
  return specs;
}

MlpShape make_encoder_shape(const ModelConfig& c) {
  MlpShape s{c.kind == ModelKind::StyleVae ? "encoders" : "encoder", c.kind == ModelKind::StyleVae ? 2u : 1u, {}, nn::Activation::None};
  s.sizes.push_back(c.features + c.labels);
  s.sizes.insert(s.sizes.end(), c.hidden.begin(), c.hidden.end());
  s.sizes.push_back(2 * c.latent);  // mu and log sigma^2
  return s;
}

MlpShape make_decoder_shape(const ModelConfig& c) {
  MlpShape s{"decoder", 1, {}, nn::Activation::Tanh};
  s.sizes.push_back(c.latent + c.labels);
  s.sizes.insert(s.sizes.end(), c.hidden.rbegin(), c.hidden.rend());
  s.sizes.push_back(c.features);
  return s;
}

}  // namespace

Model::Model(nn::Backend& backend, ModelConfig config)
    : backend_(backend),
      config_(std::move(config)),
      encoder_(make_encoder_shape(config_)),
      decoder_(make_decoder_shape(config_)),
      parameters_(backend, all_parameters(encoder_, decoder_)) {}

TrainingStep::TrainingStep(Model& model, uint32_t batch) : model_(model), batch_(batch), memory_(model.backend()) {
  const ModelConfig& c = model.config();
  nn::Backend& b = model.backend();
  const uint32_t groups = model.encoder_groups();
  const bool mixed = c.kind == ModelKind::StyleVae && c.objective == Objective::Mixed;
  // Decoder rows: [z_content; z_style; z_mixed] (style VAE, mixed), [z_content; z_style]
  // (self), [z] (evaluator). Their targets repeat the encoder input rows with period groups*B.
  decoder_rows_ = batch * (groups + (mixed ? 1 : 0));
  for (auto& in : inputs_) {
    in.encoder_input = memory_.alloc(groups, batch, model.encoder_inputs(), true);
    in.decoder_labels = memory_.alloc(decoder_rows_, 1, true);
    in.control = memory_.alloc(1, nn::kControlFloats, true);
  }
  encoder_ = std::make_unique<Mlp>(b, model.parameters(), model.encoder_shape(), batch);
  decoder_ = std::make_unique<Mlp>(b, model.parameters(), model.decoder_shape(), decoder_rows_);
  stats_ = encoder_->output();
  d_stats_ = memory_.alloc(groups, batch, 2 * c.latent);
  eps_ = memory_.alloc(groups * batch, c.latent);
  kl_rows_ = memory_.alloc(groups * batch, 1);
  decoder_input_ = memory_.alloc(decoder_rows_, model.decoder_inputs());
  d_decoder_input_ = memory_.alloc(decoder_rows_, model.decoder_inputs());
  d_output_ = memory_.alloc(decoder_rows_, c.features);
  sq_rows_ = memory_.alloc(decoder_rows_, 1);
  const uint32_t blocks = decoder_rows_ / batch;
  losses_ = memory_.alloc(blocks + groups, 1, true);
  record(0);
  record(1);
}

void TrainingStep::record(int set) {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const StepInputs& in = inputs_[set];
  const uint32_t groups = model_.encoder_groups(), B = batch_, L = c.latent;
  const bool mixed = decoder_rows_ > groups * B;
  const nn::Tensor latents = decoder_input_.col_range(0, L);
  const nn::Tensor d_latents = d_decoder_input_.col_range(0, L);

  b.begin_plan();
  if (c.labels > 0) b.onehot(in.decoder_labels, decoder_input_.col_range(L, c.labels));
  encoder_->record_forward(in.encoder_input);
  b.reparameterize(stats_.flatten_groups(), in.control, 0, eps_, latents.row_range(0, groups * B), kl_rows_);
  if (mixed)
    b.adain(latents.row_range(0, B), latents.row_range(B, B), c.alpha, c.adain_epsilon, latents.row_range(2 * B, B));
  decoder_->record_forward(decoder_input_);

  const nn::Tensor target = in.encoder_input.flatten_groups().col_range(0, c.features);
  const float mean_scale = 1.0f / float(B * c.features);  // each block's MSE is a mean over B x features
  b.mse(decoder_->output(), target, mean_scale, true, d_output_, sq_rows_);
  const uint32_t blocks = decoder_rows_ / B;
  b.segment_sums(sq_rows_, B, mean_scale, losses_.row_range(0, blocks));
  b.segment_sums(kl_rows_, B, 1.0f / float(B), losses_.row_range(blocks, groups));

  decoder_->record_backward(decoder_input_, d_output_, &d_decoder_input_);
  if (mixed)  // the mixed latents' gradient flows into both encoders' latents
    b.adain_backward(latents.row_range(0, B), latents.row_range(B, B), c.alpha, c.adain_epsilon,
                     d_latents.row_range(2 * B, B), d_latents.row_range(0, B), d_latents.row_range(B, B));
  b.reparameterize_backward(stats_.flatten_groups(), eps_, d_latents.row_range(0, groups * B), c.beta / float(B),
                            d_stats_.flatten_groups());
  encoder_->record_backward(in.encoder_input, d_stats_, nullptr);
  const ParameterSet& p = model_.parameters();
  b.adam(p.flat_values(), p.flat_gradients(), p.flat_m(), p.flat_v(), in.control, {});
  plans_[set] = memory_.end_plan();
}

std::vector<std::string> loss_names(const ModelConfig& c) {
  if (c.kind == ModelKind::Evaluator) return {"recon", "kl"};
  if (c.objective == Objective::Self) return {"recon_content", "recon_style", "kl_content", "kl_style"};
  return {"recon_content", "recon_style", "recon_mixed", "kl_content", "kl_style"};
}

float total_loss(const ModelConfig& config, const std::vector<float>& terms) {
  const size_t kls = config.kind == ModelKind::StyleVae ? 2 : 1;
  float total = 0;
  for (size_t i = 0; i < terms.size(); ++i) total += (i + kls >= terms.size() ? config.beta : 1.0f) * terms[i];
  return total;
}

}  // namespace emovae::model
