#pragma once
// The temporal style model (ModelKind::Temporal, docs/method.md), written once against
// nn::Backend. It works on clips of kTemporalClip consecutive frames:
// - a content encoder reads each frame's window of `window` frames (a convolution over time),
//   then two layers each read two consecutive rows of the one below (strided convolutions), so
//   a clip becomes kTemporalSteps content steps of `latent` channels;
// - each clip's steps are normalised over time, per channel (instance normalisation): what is
//   left is the shape of the motion, not its posture or its amplitude, which the style owns;
// - the decoder reads each normalised step beside a style label and the step's own
//   kTemporalStride frames (so that the change can depend on the pose, as the residual frame
//   decoder's does) and writes the change of those frames (an upsampling by as many); the clip
//   plus the change is the clip in that style.
// Its training step (TemporalStep) takes batches of clips of every content and style: each
// clip is decoded with its own style (the change must be none), with the batch's style (the
// weak pairs' aligned take is the target where the clip is a normal take with one; the change's
// frame-to-frame differences are kept small; a window critic may score it), and the stylised
// clip, encoded again, decoded with the clip's own style must give the clip back (the cycle).
// The stylised clip is data for that way back: its gradient trains the model to take a style
// off, through the same weights, and does not reach the first pass.
#include <array>
#include <memory>

#include "host/model/critic.h"
#include "host/model/vae.h"

namespace emovae::model {

constexpr uint32_t kTemporalClip = kCriticWindow;  // frames per clip: one critic window
constexpr uint32_t kTemporalStride = 4;            // frames per content step
constexpr uint32_t kTemporalSteps = kTemporalClip / kTemporalStride;

MlpShape temporal_encoder_shape(const ModelConfig& config);
MlpShape temporal_decoder_shape(const ModelConfig& config);
// The decoder's inputs per step: normalised content, one-hot label, the step's frames.
uint32_t temporal_decoder_inputs(const ModelConfig& config);
// Writes each step's kTemporalStride frames of `frames` (rows of frames back to back) beside
// its content and label in `decoder_input` (rows of steps), as the decoder reads them.
void record_step_frames(nn::Backend& backend, const ModelConfig& config, const nn::Tensor& frames,
                        const nn::Tensor& decoder_input);
// Empty when the config's sizes suit the temporal model's views; else what does not.
std::string temporal_problem(const ModelConfig& config);

// Instance normalisation over time: rows [k * kTemporalSteps, (k + 1) * kTemporalSteps) of
// `codes` (one clip each) to zero mean and unit deviation per column, into `out`. It is AdaIN
// against `unit` (kTemporalSteps rows of +1 and -1: mean 0, deviation 1), one op per clip.
class InstanceNorm {
 public:
  InstanceNorm(nn::Backend& backend, uint32_t channels, float epsilon);
  void record(const nn::Tensor& codes, const nn::Tensor& out) const;
  // d_codes += the gradient through it of d_out.
  void record_backward(const nn::Tensor& codes, const nn::Tensor& d_out, const nn::Tensor& d_codes) const;

 private:
  nn::Backend& backend_;
  float epsilon_;
  nn::Allocations memory_;
  nn::Tensor unit_, d_unit_;  // d_unit_: where AdaIN's gradient into its style goes (never read)
};

// The smoothness term's differences: `changes` holds clips of kTemporalClip rows; row i of
// clip k of `differences` (kTemporalClip - 1 rows per clip) gets its row i + 1 minus row i (one
// op per clip: clips are not consecutive).
void record_frame_differences(nn::Backend& backend, const nn::Tensor& changes, const nn::Tensor& differences);
// Its backward: each difference's gradient added into its later row and taken from its earlier.
void record_frame_differences_backward(nn::Backend& backend, const nn::Tensor& d_differences, const nn::Tensor& d_changes);

class TemporalStep : public Step {
 public:
  // `batch`: frames, a multiple of kTemporalClip (its clips); `table` and `loss_ring` as for
  // TrainingStep. Inputs: frames [batch, 3] (the clips' rows), decoder_labels [2 x steps, 1]
  // (each step's own style, then the batch's), mixed_targets [batch, 3] and mixed_weights
  // [batch, 1] (the aligned takes, weight 1 where there is one), control, and an adversarial
  // critic's inputs as TrainingStep's.
  TemporalStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring);
  ~TemporalStep() override;
  StepInputs& inputs(int set) override { return inputs_[set]; }
  nn::PlanId plan(int set) const override { return plans_[set]; }
  uint32_t clips() const { return clips_; }

 private:
  void record(int set);
  Model& model_;
  uint32_t clips_;
  nn::Tensor table_, ring_;
  std::array<StepInputs, 2> inputs_;
  std::array<nn::PlanId, 2> plans_{};
  std::unique_ptr<ParameterSet> cycle_gradients_;  // the way back's gradients, added into the model's
  std::unique_ptr<Mlp> encoder_, decoder_, cycle_encoder_, cycle_decoder_;
  std::unique_ptr<InstanceNorm> norm_;
  std::unique_ptr<CriticTerm> critic_;
  nn::Allocations memory_;  // after the Mlps and sets: its plans go before their tensors
  nn::Tensor cycle_index_, encoder_input_, clip_frames_, decoder_input_, d_decoder_input_, d_codes_, d_output_, zeros_, zero_codes_,
      targets_, residual_targets_, stylised_, sq_rows_, cycle_input_, cycle_decoder_input_, d_cycle_decoder_input_,
      d_cycle_codes_, cycle_targets_, d_cycle_output_, cycle_sq_, differences_, d_differences_, smooth_sq_, losses_;
};

}  // namespace emovae::model
