#include "host/model/conv_stack.h"

#include <algorithm>
#include <stdexcept>

namespace emovae::model {
namespace {
std::string weight(const ConvShape& s, size_t layer) { return s.name + ".conv" + std::to_string(layer) + ".weight"; }
std::string bias(const ConvShape& s, size_t layer) { return s.name + ".conv" + std::to_string(layer) + ".bias"; }
uint32_t upsampled(uint32_t frames, const ConvLayer& layer) { return layer.upsample ? 2 * frames : frames; }
}  // namespace

uint32_t ConvShape::frames_after(uint32_t frames, size_t layer) const {
  const size_t last = std::min(layer, layers.size() - 1);
  for (size_t l = 0; l <= last && frames > 0; ++l) frames = layers[l].window.steps(upsampled(frames, layers[l]));
  return frames;
}

std::vector<ParameterSpec> conv_parameters(const ConvShape& s) {
  std::vector<ParameterSpec> specs;
  for (size_t l = 0; l < s.layers.size(); ++l) {
    const uint32_t fan_in = s.layers[l].window.size * s.layer_inputs(l);
    specs.push_back({weight(s, l), 1, s.layers[l].channels, fan_in, fan_in});
    specs.push_back({bias(s, l), 1, 1, s.layers[l].channels, fan_in});
  }
  return specs;
}

ConvStack::ConvStack(nn::Backend& backend, const ParameterSet& parameters, ConvShape shape, uint32_t clips,
                     uint32_t frames, const ParameterSet* gradients)
    : backend_(backend),
      parameters_(parameters),
      gradients_(gradients ? *gradients : parameters),
      shape_(std::move(shape)),
      clips_(clips),
      input_frames_(frames),
      memory_(backend) {
  if (shape_.layers.empty()) throw std::invalid_argument("ConvStack " + shape_.name + ": no layers");
  for (size_t l = 0; l < shape_.layers.size(); ++l) {
    const ConvLayer& layer = shape_.layers[l];
    const uint32_t in_frames = upsampled(frames, layer), in_channels = shape_.layer_inputs(l);
    frames = layer.window.steps(in_frames);
    if (frames == 0)
      throw std::invalid_argument("ConvStack " + shape_.name + ": layer " + std::to_string(l) + "'s window of " +
                                  std::to_string(layer.window.size) + " frames does not fit its " +
                                  std::to_string(in_frames) + " input frames");
    frames_.push_back(frames);
    upsampled_.push_back(layer.upsample ? memory_.alloc(clips * in_frames, in_channels) : nn::Tensor{});
    d_upsampled_.push_back(layer.upsample ? memory_.alloc(clips * in_frames, in_channels) : nn::Tensor{});
    windows_.push_back(memory_.alloc(clips * frames, layer.window.size * in_channels));
    d_windows_.push_back(memory_.alloc(clips * frames, layer.window.size * in_channels));
    outputs_.push_back(memory_.alloc(clips * frames, layer.channels));
    d_outputs_.push_back(memory_.alloc(clips * frames, layer.channels));
  }
}

void ConvStack::record_forward(const nn::Tensor& input) {
  if (input.rows != clips_ * input_frames_ || input.cols != shape_.inputs)
    throw std::invalid_argument("ConvStack " + shape_.name + ": input must be " + std::to_string(clips_ * input_frames_) +
                                "x" + std::to_string(shape_.inputs) + ", got " + input.shape());
  const size_t layers = shape_.layers.size();
  for (size_t l = 0; l < layers; ++l) {
    const ConvLayer& layer = shape_.layers[l];
    nn::Tensor source = l == 0 ? input : outputs_[l - 1];
    const uint32_t in_frames = source.rows / clips_;
    if (layer.upsample) {
      backend_.repeat_rows(source, 2, 1.0f, upsampled_[l]);
      source = upsampled_[l];
    }
    backend_.time_windows(source, upsampled(in_frames, layer), layer.window, windows_[l]);
    backend_.linear(windows_[l], parameters_.value(weight(shape_, l)), parameters_.value(bias(shape_, l)), outputs_[l],
                    l + 1 == layers ? nn::Activation::None : nn::Activation::LeakyRelu);
  }
}

void ConvStack::record_backward(const nn::Tensor& d_output, const nn::Tensor* d_input, bool parameter_gradients) {
  for (size_t l = shape_.layers.size(); l-- > 0;) {
    const ConvLayer& layer = shape_.layers[l];
    const nn::Tensor& delta = l + 1 == shape_.layers.size() ? d_output : d_outputs_[l];
    if (parameter_gradients)
      backend_.linear_backward_params(delta, windows_[l], gradients_.gradient(weight(shape_, l)),
                                      gradients_.gradient(bias(shape_, l)));
    if (l == 0 && !d_input) break;
    // The windows hold copies of the leaky ReLU outputs below (none below the first layer), so
    // masking their gradient by them is the leaky ReLU's backward, before the copies are summed.
    backend_.linear_backward_input(delta, parameters_.value(weight(shape_, l)), d_windows_[l],
                                   l > 0 ? &windows_[l] : nullptr, nn::Activation::LeakyRelu);
    const nn::Tensor& below = l > 0 ? d_outputs_[l - 1] : *d_input;
    const uint32_t in_frames = upsampled(below.rows / clips_, layer);
    backend_.time_windows_backward(d_windows_[l], in_frames, layer.window, layer.upsample ? d_upsampled_[l] : below);
    if (layer.upsample) backend_.sum_rows(d_upsampled_[l], 2, 1.0f, below);
  }
}

void ConvStack::record_penalty_backward(const nn::Tensor& seed, const nn::Tensor& u_input, const ParameterSet& into) {
  const size_t layers = shape_.layers.size();
  if (penalty_u_.empty())
    for (size_t l = 0; l < layers; ++l) {
      if (shape_.layers[l].upsample)
        throw std::invalid_argument("ConvStack " + shape_.name + ": no penalty backward through an upsampling layer");
      penalty_u_.push_back(memory_.alloc(outputs_[l].rows, outputs_[l].cols));
      zero_biases_.push_back(memory_.alloc(1, shape_.layers[l].channels));
      unused_bias_gradients_.push_back(memory_.alloc(1, shape_.layers[l].channels));
    }
  nn::Tensor u = u_input;  // P's gradient with respect to the gradient of layer l's input
  for (size_t l = 0; l < layers; ++l) {
    const ConvLayer& layer = shape_.layers[l];
    // The backward masked each layer's input gradient by the slopes of the leaky ReLU below it.
    if (l > 0) backend_.scale_by_activation(u, outputs_[l - 1], nn::Activation::LeakyRelu, u);
    backend_.time_windows(u, u.rows / clips_, layer.window, d_windows_[l]);
    const nn::Tensor& delta = l + 1 == layers ? seed : d_outputs_[l];
    backend_.linear_backward_params(delta, d_windows_[l], into.gradient(weight(shape_, l)), unused_bias_gradients_[l]);
    if (l + 1 < layers) {
      backend_.linear(d_windows_[l], parameters_.value(weight(shape_, l)), zero_biases_[l], penalty_u_[l],
                      nn::Activation::None);
      u = penalty_u_[l];
    }
  }
}

}  // namespace emovae::model
