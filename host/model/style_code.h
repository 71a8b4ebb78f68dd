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

struct StyleCodeShapes {
  ConvShape content, style, decoder;
  uint32_t channels, code, labels;  // of the networks; of the code; styles the classifier tells apart
};
StyleCodeShapes style_code_shapes(const ModelConfig& config);
// The convolutions', the classifier's ("style.head") and the decoder's AdaIN layer's
// ("decoder.adain": code -> scales and shifts) parameters.
std::vector<ParameterSpec> style_code_parameters(const ModelConfig& config);
// Empty when the config's sizes suit the model; else what does not.
std::string style_code_problem(const ModelConfig& config);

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
  // are added). Writes the steps' and the code's gradients where given.
  void record_backward(const nn::Tensor& steps, const nn::Tensor& code, const nn::Tensor& d_output,
                       const nn::Tensor* d_steps, const nn::Tensor* d_code);
  const nn::Tensor& output() const { return output_; }
  const nn::Tensor& change() const { return conv_.output(); }

 private:
  nn::Backend& backend_;
  const ParameterSet& parameters_;
  const ParameterSet& gradients_;
  ConvStack conv_;
  uint32_t steps_per_clip_;
  nn::Allocations memory_;
  nn::Tensor scale_shift_, modulated_, d_modulated_, d_scale_shift_, d_steps_scratch_, output_;
};

// One training step over `clips` windows A and as many windows B of unpaired takes, each with
// its take's style (the pilot's terms, docs/emotion-measurements.md): y = A made in B's style,
// the decoder given A's content steps, B's code and A's frames.
// - recon: A decoded with its own code gives A;
// - classify: 0.1 x the classifier's cross-entropy on A's and B's codes against their styles;
// - style_code and style_class: y's code equals B's (held fixed) and is classified as B's style;
// - content: y's content steps equal A's (held fixed);
// - cycle: y decoded with A's code gives A back, the gradient flowing through y into the first
//   pass (the full cycle);
// - smooth: the squared frame-to-frame differences of y's change.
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
  uint32_t clips() const { return clips_; }

 private:
  void record(int set);
  Model& model_;
  uint32_t clips_;
  StyleCodeShapes shapes_;
  nn::Tensor table_, ring_;
  std::array<StepInputs, 2> inputs_;
  std::array<nn::PlanId, 2> plans_{};
  // The second passes (through y) write their gradients here; the step adds them to the first's.
  std::unique_ptr<ParameterSet> second_gradients_;
  std::unique_ptr<ContentPass> content_, content_y_;
  std::unique_ptr<StylePass> style_, style_y_;
  std::unique_ptr<DecoderPass> decoder_, decoder_y_;
  nn::Allocations memory_;  // after the passes: its plans go before their tensors
  nn::Tensor frames_, decoder_steps_, decoder_frames_, d_decoder_steps_, d_content_steps_, d_codes_, d_logits_, ce_rows_,
      sq_recon_, d_output_, d_content_y_, sq_content_, d_code_y_, sq_code_y_, d_logits_y_, ce_y_, d_code_back_,
      d_steps_back_, d_output_back_, sq_cycle_, pairs_, differences_, zeros_, d_differences_, d_pairs_, sq_smooth_,
      d_from_passes_, losses_;
};

}  // namespace emovae::model
