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

// Columns of each row the critic reads: a frame (or change), a frame beside its velocity, or a
// normal frame beside the frame that stands for it (pairs).
uint32_t critic_inputs(const ModelConfig& config);
// The first of those columns that holds the generated (or real take's) frame: 0, or, for pairs,
// after the normal frame.
uint32_t critic_candidate_column(const ModelConfig& config);
// Velocities (CriticInput::Velocities): `windows` holds windows of kCriticWindow frames in its
// first `features` columns; the next `features` of each row get the frame minus the frame
// before it in its window. A window's first row's are never written: they stay 0, as allocated.
void record_velocities(nn::Backend& backend, const nn::Tensor& windows, uint32_t features);
// Its backward, in place: each row's velocity gradient is added into its frame's gradient and
// taken from the previous frame's, within its window.
void record_velocities_backward(nn::Backend& backend, const nn::Tensor& d_windows, uint32_t features);

// The critic's scores: one per style label, and for an adversarial critic the generated class
// (index config.labels) last.
uint32_t critic_classes(const ModelConfig& config);
MlpShape critic_shape(const ModelConfig& config);

// The adversarial critic's learning rate, as a fraction of the model's: below it, as Aberman et
// al.'s and most GANs' discriminators, so that the model can follow what it learns.
constexpr float kAdversaryLearningRateRatio = 0.5f;

}  // namespace emovae::model
