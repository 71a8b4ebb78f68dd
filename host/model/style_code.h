#pragma once
// The style-code model (ModelKind::StyleCode), written once against nn::Backend: a style taken
// from a clip as one code, put on any content by AdaIN (docs/emotion-measurements.md, the last
// section, is the pilot it follows). Over windows of kStyleCodeClip frames:
// - the content encoder: three convolutions over time (the last two halve it), then instance
//   normalisation per clip and channel: content steps of kStyleCodeStride frames that keep the
//   motion's shape and lose its posture and amplitude, which the style owns;
// - the style encoder: three convolutions (two halve time), averaged over time into one code
//   per clip, and a linear classifier of the code's style;
// - the decoder: the content steps scaled and shifted per channel by a linear layer of a code
//   (AdaIN), then convolutions that upsample back to frames and write a change, added to the
//   clip's own features (the clip in the code's style).
// Each pass of a network over a batch of clips is an object that owns its activations, so one
// training step runs a network several times (the full cycle) through the same weights.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "host/model/config.h"
#include "host/model/conv_stack.h"
#include "host/model/vae.h"

namespace emovae::model {

constexpr uint32_t kStyleCodeClip = 64;   // frames of a training window
constexpr uint32_t kStyleCodeStride = 4;  // frames per content step
// The adversary (ModelConfig::has_style_adversary, the pilot's): a critic of short patches that
// reads a window's features beside kCriticDifferenceScale times their frame-to-frame
// differences and gives one score per style per patch of kStyleCodeStride frames; only the
// target style's score is used. Hinge loss; R1 on real windows every kPenaltySteps steps (lazy:
// weighted by that many), gamma ModelConfig::penalty_gamma (none at 0); its own Adam.
constexpr float kCriticDifferenceScale = 10.0f;
constexpr uint32_t kPenaltySteps = 4;
constexpr float kCriticLearningRate = 1e-4f;
constexpr nn::AdamConfig kCriticAdam{0.5f, 0.99f, 1e-8f};
ConvShape style_critic_shape(const ModelConfig& config);

struct StyleCodeShapes {
  ConvShape content, style, decoder;
  uint32_t channels, code, labels;  // of the networks; of the code; styles the classifier tells apart
  std::vector<float> scales;        // of the change per feature (ModelConfig::change_scales; empty: 1)
};
StyleCodeShapes style_code_shapes(const ModelConfig& config);
// The convolutions', the classifier's ("style.head") and the decoder's AdaIN layer's
// ("decoder.adain": code -> scales and shifts) parameters.
std::vector<ParameterSpec> style_code_parameters(const ModelConfig& config);
// Empty when the config's sizes suit the model; else what does not.
std::string style_code_problem(const ModelConfig& config);
// Frames (rows x features) in the units the model reads (ModelConfig::feature_spreads): each
// feature minus its mean over its spread; as they are without spreads.
std::vector<float> standardized_features(const ModelConfig& config, std::vector<float> frames);
// A change the model wrote in those units, back in the features' own: times each spread.
void scale_change_to_features(const ModelConfig& config, std::vector<float>& change);

// Frames of `clips` clips -> their content steps, normalised [clips x frames / stride, channels].
class ContentPass {
 public:
  ContentPass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes, uint32_t clips,
              uint32_t frames, float epsilon, const ParameterSet* gradients = nullptr);
  void record_forward(const nn::Tensor& frames);
  // d_steps: the gradient with respect to steps(); d_frames, where given, gets the frames'.
  void record_backward(const nn::Tensor& d_steps, const nn::Tensor* d_frames);
  const nn::Tensor& steps() const { return steps_; }
  uint32_t steps_per_clip() const { return conv_.output_frames(); }

 private:
  nn::Backend& backend_;
  ConvStack conv_;
  float epsilon_;
  nn::Allocations memory_;
  nn::Tensor steps_, d_conv_;
};

// Frames of `clips` clips -> one code per clip [clips, code] and its style logits [clips, labels].
class StylePass {
 public:
  StylePass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes, uint32_t clips,
            uint32_t frames, const ParameterSet* gradients = nullptr);
  void record_forward(const nn::Tensor& frames);
  // d_code and d_logits: the gradients with respect to code() and logits() (d_code is added to
  // in place: the classifier's gradient joins it).
  void record_backward(const nn::Tensor& d_code, const nn::Tensor& d_logits, const nn::Tensor* d_frames);
  const nn::Tensor& code() const { return code_; }
  const nn::Tensor& logits() const { return logits_; }

 private:
  nn::Backend& backend_;
  const ParameterSet& parameters_;
  const ParameterSet& gradients_;
  ConvStack conv_;
  nn::Allocations memory_;
  nn::Tensor code_, logits_, d_code_head_, d_conv_;
};

// Content steps, a code per clip and the clips' frames -> the frames plus the change the decoder
// writes [clips x frames, features].
class DecoderPass {
 public:
  DecoderPass(nn::Backend& backend, const ParameterSet& parameters, const StyleCodeShapes& shapes, uint32_t clips,
              uint32_t frames, const ParameterSet* gradients = nullptr);
  void record_forward(const nn::Tensor& steps, const nn::Tensor& code, const nn::Tensor& frames);
  // d_output: the gradient with respect to output() (the frames' own is d_output itself: they
  // are added). Writes the steps' and the code's gradients.
  void record_backward(const nn::Tensor& steps, const nn::Tensor& code, const nn::Tensor& d_output,
                       const nn::Tensor& d_steps, const nn::Tensor& d_code);
  const nn::Tensor& output() const { return output_; }
  const nn::Tensor& change() const { return mask_.valid() ? masked_ : conv_.output(); }

 private:
  nn::Backend& backend_;
  const ParameterSet& parameters_;
  const ParameterSet& gradients_;
  ConvStack conv_;
  uint32_t steps_per_clip_;
  nn::Allocations memory_;
  nn::Tensor scale_shift_, modulated_, d_modulated_, d_scale_shift_, output_;
  // With change scales: the convolutions' change scaled per feature, as a clip affine over all
  // the rows with scale mask - 1 and shift 0; its unused gradient of the mask.
  nn::Tensor mask_, masked_, d_change_, d_mask_;
};

// Frames of `clips` clips -> the critic's scores [clips x frames / kStyleCodeStride, labels].
class CriticPass {
 public:
  CriticPass(nn::Backend& backend, const ParameterSet& critic, const ModelConfig& config, uint32_t clips,
             uint32_t frames, const ParameterSet* gradients = nullptr);
  void record_forward(const nn::Tensor& frames);
  // d_scores -> the critic's parameter gradients (with parameter_gradients) and, where given,
  // the frames' gradient.
  void record_backward(const nn::Tensor& d_scores, const nn::Tensor* d_frames, bool parameter_gradients);
  // After record_backward(seed, &d_frames, false): given u_frames = dP/d(d_frames) for a penalty
  // P of that gradient, P's gradients of the critic's weights into `into` (ConvStack's).
  void record_penalty_backward(const nn::Tensor& seed, const nn::Tensor& u_frames, const ParameterSet& into);
  const nn::Tensor& scores() const { return conv_.output(); }

 private:
  nn::Backend& backend_;
  ConvStack conv_;
  uint32_t frames_, features_;
  nn::Allocations memory_;
  nn::Tensor input_, d_input_, u_input_;  // the features beside their scaled differences, and gradients of it
};

// One training step over `clips` windows A and as many windows B of unpaired takes, each with
// its take's style (the pilot's terms, docs/emotion-measurements.md): y = A made in B's style,
// the decoder given A's content steps, B's code and A's frames.
// - recon: A decoded with its own code gives A;
// - classify: 0.1 x (the classifier's mean cross-entropy on A's codes + on B's), against their
//   styles (the pilot's);
// - style_code and style_class: y's code equals B's (held fixed) and is classified as B's style;
// - content: y's content steps equal A's (held fixed);
// - cycle: y decoded with A's code gives A back, the gradient flowing through y into the first
//   pass (the full cycle);
// - smooth: the squared frame-to-frame differences of y's change;
// - adversary (with one): minus the critic's mean score of y in B's style.
// The critic then learns from B (real) and y (generated) in B's style, hinge loss, and on the
// penalty steps R1 on B; loss terms "critic" and "penalty" (0 between penalty steps) are its own.
// Inputs: frames [2 x clips x kStyleCodeClip, 3] (A's rows, then B's, as references into the
// table), encoder_labels [2 x clips, 1] (their styles), control.
class StyleCodeStep : public Step {
 public:
  // `batch`: frames of the A windows (a multiple of kStyleCodeClip); `table` and `loss_ring` as
  // for TrainingStep.
  StyleCodeStep(Model& model, uint32_t batch, const nn::Tensor& table, const nn::Tensor& loss_ring);
  ~StyleCodeStep() override;
  StepInputs& inputs(int set) override { return inputs_[set]; }
  nn::PlanId plan(int set) const override { return plans_[set]; }
  // With an adversary and an R1 weight, every kPenaltySteps-th step (from step 0) runs the plan with R1.
  nn::PlanId plan_for(int set, uint64_t step) const override {
    return penalised_ && step % kPenaltySteps == 0 ? penalty_plans_[set] : plans_[set];
  }
  uint32_t clips() const { return clips_; }

 private:
  nn::PlanId record(int set, bool penalty);
  void record_adversary(const StepInputs& in, bool penalty);
  Model& model_;
  uint32_t clips_;
  StyleCodeShapes shapes_;
  nn::Tensor table_, ring_;
  std::array<StepInputs, 2> inputs_;
  std::array<nn::PlanId, 2> plans_{}, penalty_plans_{};
  bool penalised_ = false;  // penalty_plans_ recorded (an adversary with an R1 weight)
  // The second passes (through y) write their gradients here; the step adds them to the first's.
  std::unique_ptr<ParameterSet> second_gradients_;
  std::unique_ptr<ContentPass> content_, content_y_;
  std::unique_ptr<StylePass> style_, style_y_;
  std::unique_ptr<DecoderPass> decoder_, decoder_y_;
  std::unique_ptr<ParameterSet> penalty_gradients_;  // R1's of the critic, added into its own
  std::unique_ptr<CriticPass> critic_;               // over [B; y]
  nn::Allocations memory_;  // after the passes: its plans go before their tensors
  nn::Tensor frames_, decoder_steps_, decoder_frames_, d_decoder_steps_, d_content_steps_, d_codes_, d_logits_, ce_rows_,
      sq_recon_, d_output_, d_content_y_, sq_content_, d_code_y_, sq_code_y_, d_logits_y_, ce_y_, d_code_back_,
      d_steps_back_, d_output_back_, sq_cycle_, differences_, zeros_, d_differences_, sq_smooth_,
      d_from_passes_, losses_, critic_frames_, zero_scores_, d_scores_, score_rows_, d_critic_frames_, zero_frames_,
      u_frames_, penalty_sq_, zero_loss_;
};

}  // namespace emovae::model
