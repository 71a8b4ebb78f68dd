#pragma once
// Trains a style model's window critic (model/critic.h) before the model itself: on windows of
// kCriticWindow consecutive frames of the real clips in the model's styles that its data holds
// (a held-out fold's withheld takes are not in it, so the critic never sees them), each labelled
// with its clip's style; squared error of the tanh scores against the one-hot style, Adam. A pure
// function of (data, seed) on each backend: the trainer runs it again when a run resumes, so
// the resumed model meets the same critic.
#include <cstdint>
#include <string>
#include <vector>

#include "host/model/vae.h"
#include "host/run/training_data.h"

namespace emovae::run {

// A window of kCriticWindow rows of a clip from `first_row` (clamped to `clip_last`: a clip
// shorter than a window repeats its last frame), labelled with its style. A change window
// (critic of changes) is of a normal clip, `take` naming which of its aligned takes in `style`
// gives the changed frames (style 0: none, a zero change).
struct CriticWindow {
  uint32_t first_row, clip_last, style, take;
  bool paired = false;  // a normal clip's window, its frames standing for the aligned take's (style > 0)
};

// Frame i of a window: the row of its clip, and the row shown for it (the aligned take's for a
// paired window in an emotion, else the same row).
struct WindowFrame {
  uint32_t row, shown;
};
WindowFrame window_frame(const TrainingData& data, const CriticWindow& window, uint32_t i);

// The windows a critic learns from, 8 frames apart from `offset`. Frames (and velocities): every clip in the
// model's styles (what an adversarial critic is also shown as real, beside the model). Change
// and pairs: every normal clip with aligned takes, once per aligned take and once unchanged (the
// normal class).
std::vector<CriticWindow> critic_windows(const TrainingData& data, model::CriticInput input, uint32_t offset);

struct CriticReport {
  uint32_t windows = 0;             // per epoch
  std::vector<float> epoch_losses;  // mean squared error per epoch
  double accuracy = 0;              // of its last epoch: windows whose highest score is their style
};

// `table`: data's frames on the device (as the trainer holds them). Writes the model's critic
// parameters.
CriticReport train_critic(model::Model& model, const TrainingData& data, const nn::Tensor& table, uint64_t seed);

// One line for the training log: windows, epochs, first and last loss, accuracy.
std::string critic_summary(const CriticReport& report);

}  // namespace emovae::run
