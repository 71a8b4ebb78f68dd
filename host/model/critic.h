#pragma once
// The window critic (ModelConfig::critic_weight, docs/method.md): a small network that tells the
// style of a window of kCriticWindow consecutive frames. Its first layer reads each frame, the
// next two read 4 and then 8 consecutive outputs of the layer below (strided convolutions over
// time, done as folded rows: Mlp), and a tanh gives one score per style label. It is trained on
// windows of real takes (run/critic_training.h) and then frozen: the style model's training step
// only passes gradients through it, into the frames it generated. An adversarial critic
// (CriticTraining::Adversarial) has one score more, "generated", and goes on learning beside the
// model: each step it is shown the step's generated windows as that class and as many windows
// of real takes as their styles.
#include "host/model/config.h"
#include "host/model/mlp.h"

namespace emovae::model {

constexpr uint32_t kCriticWindow = 32;  // frames: the product of the critic's folds (1 x 4 x 8)

// The critic's scores: one per style label, and for an adversarial critic the generated class
// (index config.labels) last.
uint32_t critic_classes(const ModelConfig& config);
MlpShape critic_shape(const ModelConfig& config);

// The adversarial critic's learning rate, as a fraction of the model's: below it, as Aberman et
// al.'s and most GANs' discriminators, so that the model can follow what it learns.
constexpr float kAdversaryLearningRateRatio = 0.5f;

}  // namespace emovae::model
