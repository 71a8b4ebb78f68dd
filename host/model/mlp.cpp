#include "host/model/mlp.h"

#include <stdexcept>

namespace emovae::model {
namespace {
std::string weight(const MlpShape& s, size_t layer) { return s.name + ".fc" + std::to_string(layer) + ".weight"; }
std::string bias(const MlpShape& s, size_t layer) { return s.name + ".fc" + std::to_string(layer) + ".bias"; }
}  // namespace

std::vector<ParameterSpec> mlp_parameters(const MlpShape& s) {
  std::vector<ParameterSpec> specs;
  for (size_t l = 0; l + 1 < s.sizes.size(); ++l) {
    specs.push_back({weight(s, l), s.groups, s.sizes[l + 1], s.sizes[l], s.sizes[l]});
    specs.push_back({bias(s, l), s.groups, 1, s.sizes[l + 1], s.sizes[l]});
  }
  return specs;
}

Mlp::Mlp(nn::Backend& backend, const ParameterSet& parameters, MlpShape shape, uint32_t rows)
    : backend_(backend), parameters_(parameters), shape_(std::move(shape)), memory_(backend) {
  const size_t layers = shape_.sizes.size() - 1;
  const uint32_t groups = shape_.only_group >= 0 ? 1 : shape_.groups;
  for (size_t l = 0; l < layers; ++l) activations_.push_back(memory_.alloc(groups, rows, shape_.sizes[l + 1]));
  if (shape_.only_group < 0)  // inference needs no gradients
    for (size_t l = 0; l + 1 < layers; ++l) deltas_.push_back(memory_.alloc(groups, rows, shape_.sizes[l + 1]));
}

nn::Tensor Mlp::weight_value(size_t l) const {
  nn::Tensor t = parameters_.value(weight(shape_, l));
  return shape_.only_group >= 0 ? t.group(uint32_t(shape_.only_group)) : t;
}

nn::Tensor Mlp::bias_value(size_t l) const {
  nn::Tensor t = parameters_.value(bias(shape_, l));
  return shape_.only_group >= 0 ? t.group(uint32_t(shape_.only_group)) : t;
}

void Mlp::record_forward(const nn::Tensor& input) {
  const size_t layers = activations_.size();
  for (size_t l = 0; l < layers; ++l)
    backend_.linear(l == 0 ? input : activations_[l - 1], weight_value(l), bias_value(l), activations_[l],
                    l + 1 == layers ? shape_.last : nn::Activation::Relu);
}

void Mlp::record_backward(const nn::Tensor& input, const nn::Tensor& d_last, const nn::Tensor* d_input) {
  if (shape_.only_group >= 0) throw std::logic_error("Mlp: a single-group (inference) stack has no backward pass");
  for (size_t l = activations_.size(); l-- > 0;) {
    const nn::Tensor& delta = l + 1 == activations_.size() ? d_last : deltas_[l];
    const nn::Tensor& layer_input = l == 0 ? input : activations_[l - 1];
    backend_.linear_backward_params(delta, layer_input, parameters_.gradient(weight(shape_, l)),
                                    parameters_.gradient(bias(shape_, l)));
    if (l > 0)  // through the ReLU that produced this layer's input
      backend_.linear_backward_input(delta, parameters_.value(weight(shape_, l)), deltas_[l - 1], &activations_[l - 1]);
    else if (d_input)
      backend_.linear_backward_input(delta, parameters_.value(weight(shape_, l)), *d_input, nullptr);
  }
}

}  // namespace emovae::model
