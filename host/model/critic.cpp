#include "host/model/critic.h"

namespace emovae::model {

uint32_t critic_inputs(const ModelConfig& c) {
  return c.critic_input == CriticInput::Velocities || c.critic_input == CriticInput::Pairs ? 2 * c.features : c.features;
}

uint32_t critic_candidate_column(const ModelConfig& c) { return c.critic_input == CriticInput::Pairs ? c.features : 0; }

namespace {
// Rows [first, first + count) of columns [col, col + features): one part of a window.
nn::Tensor part(const nn::Tensor& t, uint32_t first, uint32_t count, uint32_t col, uint32_t features) {
  return t.row_range(first, count).col_range(col, features);
}
}  // namespace

// One op per window (not one over all rows): a window's first velocity is not its frame minus
// the previous window's last.
void record_velocities(nn::Backend& b, const nn::Tensor& windows, uint32_t f) {
  for (uint32_t first = 0; first < windows.rows; first += kCriticWindow)
    b.add_scaled(part(windows, first + 1, kCriticWindow - 1, 0, f), part(windows, first, kCriticWindow - 1, 0, f), -1.0f,
                 part(windows, first + 1, kCriticWindow - 1, f, f));
}

void record_velocities_backward(nn::Backend& b, const nn::Tensor& d, uint32_t f) {
  for (uint32_t first = 0; first < d.rows; first += kCriticWindow) {
    const nn::Tensor later = part(d, first + 1, kCriticWindow - 1, 0, f), earlier = part(d, first, kCriticWindow - 1, 0, f);
    const nn::Tensor velocity = part(d, first + 1, kCriticWindow - 1, f, f);
    b.add_scaled(later, velocity, 1.0f, later);
    b.add_scaled(earlier, velocity, -1.0f, earlier);
  }
}

uint32_t critic_classes(const ModelConfig& c) { return c.labels + (c.has_adversary() ? 1 : 0); }

MlpShape critic_shape(const ModelConfig& c) {
  // 64 channels keep it small (27k weights for 132 features and 5 labels; 35k with velocities): it is trained on a
  // few thousand windows and must not memorise them.
  MlpShape s{"critic", 1, {critic_inputs(c), 64, 64, critic_classes(c)}, nn::Activation::Tanh};
  s.folds = {1, 4, 8};
  return s;
}

}  // namespace emovae::model
