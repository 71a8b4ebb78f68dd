#pragma once
// The window critic's part of a training step (model/critic.h), for either model kind: its
// input, its score of the step's generated windows against their style (the model's term and
// its gradient into those windows' frames), and, for an adversarial critic, its own step on
// those windows and as many real ones. The step writes the generated windows (or, a critic of
// changes, gives its own tensor) and adds d_candidate() into their gradient.
#include <memory>

#include "host/model/critic.h"
#include "host/model/vae.h"

namespace emovae::model {

class CriticTerm {
 public:
  // `windows` generated windows of kCriticWindow frames a step; the memory and the inputs an
  // adversarial critic needs (real windows, their classes, its control) come from `memory`.
  CriticTerm(Model& model, uint32_t windows, nn::Allocations& memory, std::array<StepInputs, 2>& inputs);
  ~CriticTerm();
  // What the critic reads: the generated windows' rows first, then (adversarial) the real
  // windows'; empty for a critic of changes, which reads the step's own tensor.
  const nn::Tensor& input() const { return input_; }
  // Its columns that hold the generated (or real) frames, and, for pairs, the normal frames.
  nn::Tensor candidate_frames() const;
  nn::Tensor normal_frames() const;
  // Gathers the real windows (adversarial) from the data table into input().
  void record_real_windows(const StepInputs& in, const nn::Tensor& table) const;
  // Scores `input` (input(), or a critic of changes' own), writes the model's term (mean squared
  // error against the one-hot of `styles`, one per generated window) into `loss` and its
  // gradient into d_candidate(); then the adversary's own gradient and its error into
  // `adversary_loss`. Before the step's model backward pass.
  void record(const StepInputs& in, const nn::Tensor& input, const nn::Tensor& styles, const nn::Tensor& loss,
              const nn::Tensor& adversary_loss) const;
  // The model's term's gradient with respect to the generated windows' candidate frames.
  nn::Tensor d_candidate() const;
  // The adversary's Adam step (nothing for a frozen critic).
  void record_update(const StepInputs& in) const;

 private:
  Model& model_;
  uint32_t windows_;
  std::unique_ptr<Mlp> critic_;
  nn::Tensor input_, d_input_, target_, d_scores_, sq_, adversary_target_, d_adversary_, adversary_sq_;
};

}  // namespace emovae::model
