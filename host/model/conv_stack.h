#pragma once
// A stack of 1-D convolutions over time, a leaky ReLU after every layer but the last, each
// layer optionally reading its input upsampled by 2 (nearest): the encoders, decoder and critic
// of the style-code model (model/style_code.h). Its input is clips of `frames` rows back to
// back; each layer is time_windows then one linear over every clip's windows, so a layer of all
// clips is one product. Records its forward and backward into the open plan; owns the
// activations of one batch of clips.
#include <cstdint>
#include <string>
#include <vector>

#include "host/model/parameters.h"
#include "host/nn/allocations.h"

namespace emovae::model {

struct ConvLayer {
  uint32_t channels;      // output channels
  nn::TimeWindow window;  // the frames each output step reads
  bool upsample = false;  // the input repeated twice over time first (a decoder's way back up)
};

struct ConvShape {
  std::string name;  // parameter prefix, e.g. "content"
  uint32_t inputs;   // channels of the first layer's input
  std::vector<ConvLayer> layers;
  uint32_t layer_inputs(size_t layer) const { return layer == 0 ? inputs : layers[layer - 1].channels; }
  uint32_t outputs() const { return layers.back().channels; }
  // Frames per clip after layer `layer` (after all layers by default), for input clips of
  // `frames`; 0 where a window does not fit.
  uint32_t frames_after(uint32_t frames, size_t layer = SIZE_MAX) const;
};

// Weights [channels, window.size x inputs] (a window's frames side by side, as time_windows
// writes them) and biases, fan-in window.size x inputs.
std::vector<ParameterSpec> conv_parameters(const ConvShape& shape);

class ConvStack {
 public:
  // `gradients`: where record_backward writes the parameter gradients (a set of the same
  // parameters; null: `parameters`' own): a second pass through the same weights in one step
  // writes into its own set.
  ConvStack(nn::Backend& backend, const ParameterSet& parameters, ConvShape shape, uint32_t clips, uint32_t frames,
            const ParameterSet* gradients = nullptr);
  // input [clips x frames, shape.inputs] -> output() [clips x output_frames(), shape.outputs()].
  void record_forward(const nn::Tensor& input);
  // d_output: the gradient with respect to output(). Writes, with `parameter_gradients`, every
  // parameter gradient, and, when given, the gradient with respect to the input [clips x frames,
  // inputs] (a stack that only passes gradients through, such as a critic judging the model's
  // clips, needs no parameter's).
  void record_backward(const nn::Tensor& d_output, const nn::Tensor* d_input, bool parameter_gradients = true);
  // A penalty P of the input gradient that record_backward(seed, &d_input, ...) just wrote (its
  // deltas still in place, later in the same plan): given u_input = dP/d(d_input), writes P's
  // gradients of the weights into `into` (its biases' are left as they are: the input gradient
  // does not depend on them). The backward is linear in the weights given the leaky ReLUs'
  // slopes, so this is a forward pass of u through the slopes and the windows, each layer's
  // weight gradient its delta against u's windows (R1's gradient, model/style_code.h).
  // Refused for stacks that upsample.
  void record_penalty_backward(const nn::Tensor& seed, const nn::Tensor& u_input, const ParameterSet& into);
  const nn::Tensor& output() const { return outputs_.back(); }
  uint32_t output_frames() const { return frames_.back(); }
  uint32_t clips() const { return clips_; }
  const ConvShape& shape() const { return shape_; }
  const nn::Tensor& activation(size_t layer) const { return outputs_[layer]; }  // after its leaky ReLU

 private:
  nn::Backend& backend_;
  const ParameterSet& parameters_;
  const ParameterSet& gradients_;
  ConvShape shape_;
  uint32_t clips_, input_frames_;
  nn::Allocations memory_;
  std::vector<uint32_t> frames_;  // by layer: frames per clip of its output
  // By layer: its input upsampled (where it upsamples), its windows, its output, and their
  // gradients (the gradient of a layer's output is with respect to its pre-activation).
  std::vector<nn::Tensor> upsampled_, windows_, outputs_, d_upsampled_, d_windows_, d_outputs_;
  // record_penalty_backward's, made on its first call: u after each layer, zero biases, the bias
  // gradients it does not keep.
  std::vector<nn::Tensor> penalty_u_, zero_biases_, unused_bias_gradients_;
};

}  // namespace emovae::model
