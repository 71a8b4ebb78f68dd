#pragma once
// The two models of the method, written once against nn::Backend:
// - the style-transfer VAE: a content and a style encoder (one batched pair of stacks, groups
//   0 and 1), a shared decoder, emotion one-hot conditioning, trained with one of the
//   objectives of config.h;
// - the evaluator VAE: one encoder, one decoder, no conditioning.
// Encoders read a window of `window` frames around each frame and the decoder reconstructs it
// (window 1: the paper's independent frames).
// A TrainingStep records one whole step (gather, forward, losses, backward, Adam) for one batch
// size, twice: once per input set, so the host can fill one set while the device runs the
// other. The frames stay on the device in a table uploaded once; each step the host sends only
// row indices, labels and weights.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "host/model/config.h"
#include "host/model/mlp.h"
#include "host/model/parameters.h"

namespace emovae::model {

// The style VAE's (and the evaluator's) stacks: the encoders (groups 0 and 1: content and style;
// the evaluator: one) and the decoder.
MlpShape style_vae_encoder_shape(const ModelConfig& config);
MlpShape style_vae_decoder_shape(const ModelConfig& config);

class CriticTerm;

class Model {
 public:
  Model(nn::Backend& backend, ModelConfig config);
  nn::Backend& backend() const { return backend_; }
  const ModelConfig& config() const { return config_; }
  ParameterSet& parameters() { return parameters_; }
  const ParameterSet& parameters() const { return parameters_; }
  const MlpShape& encoder_shape() const { return encoder_; }
  const MlpShape& decoder_shape() const { return decoder_; }
  uint32_t encoder_groups() const { return encoder_.groups; }
  // The window critic's parameters (config().has_critic()): apart from the model's, as they are
  // trained before it and then frozen; a checkpoint does not hold them (training makes them again).
  ParameterSet* critic_parameters() const { return critic_.get(); }

 private:
  nn::Backend& backend_;
  ModelConfig config_;
  MlpShape encoder_, decoder_;
  ParameterSet parameters_;
  std::unique_ptr<ParameterSet> critic_;
};

// What the host writes before each replay (Input tensors: the plan uploads them). A frame
// reference is (row, first row of its clip, last row of its clip) in the data table: the window
// around the row stays inside its clip.
struct StepInputs {
  nn::Tensor frames;          // [groups * B, 3]: the encoders' frames, content rows then style rows
  nn::Tensor encoder_labels;  // [groups * B, 1]: each encoder row's emotion index (style VAE)
  nn::Tensor decoder_labels;  // [decoder rows, 1]: each decoder row's emotion index (style VAE)
  nn::Tensor mixed_targets;   // [B, 3]: the frames the mixed latents reconstruct (mixed term)
  nn::Tensor mixed_weights;   // [B, 1]: their weights (mixed term)
  nn::Tensor control;         // seed, step, learning rate, Adam corrections, loss slot
  // An adversarial critic's (ModelConfig::has_adversary): the rows of the real windows it is
  // shown [windows x kCriticWindow, 3] (for pairs also of the normal frames they stand for), the
  // classes of its windows [2 x windows, 1] (generated ones first, then the real ones' styles),
  // and its own control (its learning rate).
  nn::Tensor real_frames, real_base_frames, critic_labels, critic_control;
};

// A recorded training step of one batch size, as the trainer replays it: two input sets, one
// plan reading each.
class Step {
 public:
  virtual ~Step() = default;
  virtual StepInputs& inputs(int set) = 0;
  virtual nn::PlanId plan(int set) const = 0;
  // The plan the trainer's step number `step` runs on input set `set` (a step kind may run
  // another plan on some steps).
  virtual nn::PlanId plan_for(int set, uint64_t /*step*/) const { return plan(set); }
};

class TrainingStep : public Step {
 public:
  // `table`: every frame's features [frames, features], on the device; `loss_ring`: [slots,
  // loss terms], where each replay stores its loss terms in the control's slot.
  TrainingStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring);
  ~TrainingStep() override;
  uint32_t batch() const { return batch_; }
  StepInputs& inputs(int set) override { return inputs_[set]; }
  nn::PlanId plan(int set) const override { return plans_[set]; }
  uint32_t decoder_rows() const { return decoder_rows_; }

 private:
  void record(int set);
  Model& model_;
  uint32_t batch_, decoder_rows_;
  nn::Tensor table_, ring_;
  std::array<StepInputs, 2> inputs_;
  std::array<nn::PlanId, 2> plans_{};
  std::unique_ptr<Mlp> encoder_, decoder_;
  // The critic's term: the batch's first critic_windows_ x kCriticWindow content frames are runs
  // of consecutive frames (run::epoch_batches); their mixed rows, generated, are its windows.
  uint32_t critic_windows_ = 0;
  std::unique_ptr<CriticTerm> critic_;
  nn::Allocations memory_;  // after the Mlps: its plans go before their activations
  nn::Tensor encoder_input_, mixed_target_, residual_target_, zeros_, stats_, d_stats_, eps_, kl_rows_, decoder_input_, d_decoder_input_,
      d_output_, sq_rows_, losses_;
};

// The training step of the model's kind: a TrainingStep, or a TemporalStep (model/temporal.h).
std::unique_ptr<Step> make_training_step(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring);

// The loss terms a training step reports: the mean reconstruction MSE of each decoder block,
// then the batch-mean KL of each encoder, then (with a critic) the critic's mean squared error
// over the step's generated windows against their style, then (adversarial) the critic's own
// error over generated and real windows against their classes (not part of the model's loss).
std::vector<std::string> loss_names(const ModelConfig& config);

// Total training loss from the loss terms: reconstructions + beta * KLs + mu * critic.
float total_loss(const ModelConfig& config, const std::vector<float>& terms);

}  // namespace emovae::model
