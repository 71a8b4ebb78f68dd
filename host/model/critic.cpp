#include "host/model/critic.h"

namespace emovae::model {

uint32_t critic_classes(const ModelConfig& c) { return c.labels + (c.has_adversary() ? 1 : 0); }

MlpShape critic_shape(const ModelConfig& c) {
  // 64 channels keep it small (27k weights for 132 features and 5 labels): it is trained on a
  // few thousand windows and must not memorise them.
  MlpShape s{"critic", 1, {c.features, 64, 64, critic_classes(c)}, nn::Activation::Tanh};
  s.folds = {1, 4, 8};
  return s;
}

}  // namespace emovae::model
