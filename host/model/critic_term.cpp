#include "host/model/critic_term.h"

namespace emovae::model {

CriticTerm::CriticTerm(Model& model, uint32_t windows, nn::Allocations& memory, std::array<StepInputs, 2>& inputs)
    : model_(model), windows_(windows) {
  const ModelConfig& c = model.config();
  const uint32_t frames = windows * kCriticWindow, classes = critic_classes(c);
  const uint32_t shown = c.has_adversary() ? 2 * windows : windows;  // windows the critic reads
  critic_ = std::make_unique<Mlp>(model.backend(), *model.critic_parameters(), critic_shape(c), shown * kCriticWindow);
  if (c.critic_reads_frames()) input_ = memory.alloc(shown * kCriticWindow, critic_inputs(c));
  d_input_ = memory.alloc(shown * kCriticWindow, critic_inputs(c));
  target_ = memory.alloc(windows, classes);
  d_scores_ = memory.alloc(shown, classes);  // zero for the real windows: the model's term is on its own
  sq_ = memory.alloc(windows, 1);
  if (!c.has_adversary()) return;
  for (auto& in : inputs) {
    in.real_frames = memory.alloc(frames, 3, nn::HostAccess::Input);
    if (c.critic_input == CriticInput::Pairs) in.real_base_frames = memory.alloc(frames, 3, nn::HostAccess::Input);
    in.critic_labels = memory.alloc(shown, 1, nn::HostAccess::Input);
    in.critic_control = memory.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  }
  adversary_target_ = memory.alloc(shown, classes);
  d_adversary_ = memory.alloc(shown, classes);
  adversary_sq_ = memory.alloc(shown, 1);
}

CriticTerm::~CriticTerm() = default;

nn::Tensor CriticTerm::candidate_frames() const {
  const ModelConfig& c = model_.config();
  return input_.col_range(critic_candidate_column(c), c.features);
}

nn::Tensor CriticTerm::normal_frames() const { return input_.col_range(0, model_.config().features); }

nn::Tensor CriticTerm::d_candidate() const {
  const ModelConfig& c = model_.config();
  return d_input_.col_range(critic_candidate_column(c), c.features).row_range(0, windows_ * kCriticWindow);
}

void CriticTerm::record_real_windows(const StepInputs& in, const nn::Tensor& table) const {
  const ModelConfig& c = model_.config();
  if (!c.has_adversary()) return;
  nn::Backend& b = model_.backend();
  const uint32_t frames = windows_ * kCriticWindow;
  b.gather_windows(table, in.real_frames, 1, candidate_frames().row_range(frames, frames));
  if (c.critic_input == CriticInput::Pairs) b.gather_windows(table, in.real_base_frames, 1, normal_frames().row_range(frames, frames));
}

void CriticTerm::record(const StepInputs& in, const nn::Tensor& input, const nn::Tensor& styles, const nn::Tensor& loss,
                        const nn::Tensor& adversary_loss) const {
  const ModelConfig& c = model_.config();
  nn::Backend& b = model_.backend();
  const uint32_t classes = critic_classes(c);
  const float scale = 1.0f / float(windows_ * classes);
  if (c.critic_input == CriticInput::Velocities) record_velocities(b, input, c.features);
  critic_->record_forward(input);
  b.onehot(styles, target_);
  b.mse(critic_->output().row_range(0, windows_), target_, nullptr, c.critic_weight * scale, true,
        d_scores_.row_range(0, windows_), sq_);
  b.segment_sums(sq_, windows_, scale, loss);
  critic_->record_backward(input, d_scores_, &d_input_, false);
  if (c.critic_input == CriticInput::Velocities) record_velocities_backward(b, d_input_, c.features);
  if (!c.has_adversary()) return;
  // The critic's own step, from the same scores (the critic before this step's update, as the
  // model's term saw it): generated windows as the generated class, real ones as their styles.
  // Its gradient reaches only its own parameters: the generated frames are data here.
  const uint32_t shown = 2 * windows_;
  const float adversary_scale = 1.0f / float(shown * classes);
  b.onehot(in.critic_labels, adversary_target_);
  b.mse(critic_->output(), adversary_target_, nullptr, adversary_scale, true, d_adversary_, adversary_sq_);
  b.segment_sums(adversary_sq_, shown, adversary_scale, adversary_loss);
  critic_->record_backward(input, d_adversary_, nullptr);
}

void CriticTerm::record_update(const StepInputs& in) const {
  if (!model_.config().has_adversary()) return;
  const ParameterSet& q = *model_.critic_parameters();
  model_.backend().adam(q.flat_values(), q.flat_gradients(), q.flat_m(), q.flat_v(), in.critic_control, {});
}

}  // namespace emovae::model
