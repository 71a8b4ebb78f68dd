#pragma once
// The training step timed as the trainer runs it, on random frames: what `emovae bench train`
// reports, and what `emovae sweep` estimates its duration from.
#include <cstdint>
#include <string>
#include <vector>

#include "host/model/vae.h"

namespace emovae::run {

// An op label's share of the step: how often it runs per step and its mean time per step.
struct OpShare {
  std::string label;
  int per_step = 0;
  double ms = 0;
};

struct StepTiming {
  double wall_ms, device_ms;
  size_t dispatches, copies, barriers;
  uint64_t upload_bytes;     // host to device, per step
  std::vector<OpShare> ops;  // when the backend profiles
};

// A training step of a model of `config` at batch `batch`, one step queued behind the one
// running: the median over `repeats` rounds of 8 steps. With the backend profiling, also each
// op's time in the last replays.
StepTiming time_training_step(nn::Backend& backend, const model::ModelConfig& config, uint32_t batch, int repeats);

// Floating-point operations of the training step's matrix products per pair (the temporal
// model: per frame), from the layer shapes: each forward product's 2 m n k, three times (the
// forward, and the backward's products into the input and into the weights), the critic's
// included. The rest (AdaIN, losses, Adam) is linear in the sizes and left out.
double training_flops_per_pair(const model::ModelConfig& config);

}  // namespace emovae::run
