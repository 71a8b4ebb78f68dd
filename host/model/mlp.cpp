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
    specs.push_back({weight(s, l), s.groups, s.sizes[l + 1], s.layer_inputs(l), s.layer_inputs(l)});
    specs.push_back({bias(s, l), s.groups, 1, s.sizes[l + 1], s.layer_inputs(l)});
  }
  return specs;
}

Mlp::Mlp(nn::Backend& backend, const ParameterSet& parameters, MlpShape shape, uint32_t rows,
         const ParameterSet* gradients)
    : backend_(backend),
      parameters_(parameters),
      gradients_(gradients ? *gradients : parameters),
      shape_(std::move(shape)),
      memory_(backend) {
  const size_t layers = shape_.sizes.size() - 1;
  if (!shape_.folds.empty() && shape_.folds.size() != layers)
    throw std::invalid_argument("Mlp " + shape_.name + ": one fold per layer expected");
  const uint32_t groups = shape_.only_group >= 0 ? 1 : shape_.groups;
  for (size_t l = 0; l < layers; ++l) {
    if (rows % shape_.fold(l) != 0)
      throw std::invalid_argument("Mlp " + shape_.name + ": " + std::to_string(rows) + " rows do not fold by " +
                                  std::to_string(shape_.fold(l)) + " at layer " + std::to_string(l));
    rows /= shape_.fold(l);
    activations_.push_back(memory_.alloc(groups, rows, shape_.sizes[l + 1]));
    if (shape_.only_group < 0 && l + 1 < layers)  // inference needs no gradients
      deltas_.push_back(memory_.alloc(groups, rows, shape_.sizes[l + 1]));
  }
}

nn::Tensor Mlp::weight_value(size_t l) const {
  nn::Tensor t = parameters_.value(weight(shape_, l));
  return shape_.only_group >= 0 ? t.group(uint32_t(shape_.only_group)) : t;
}

nn::Tensor Mlp::bias_value(size_t l) const {
  nn::Tensor t = parameters_.value(bias(shape_, l));
  return shape_.only_group >= 0 ? t.group(uint32_t(shape_.only_group)) : t;
}

nn::Tensor Mlp::folded(const nn::Tensor& t, size_t layer) const {
  return shape_.fold(layer) == 1 ? t : t.fold_rows(shape_.fold(layer));
}

void Mlp::record_forward(const nn::Tensor& input) {
  const size_t layers = activations_.size();
  for (size_t l = 0; l < layers; ++l)
    backend_.linear(folded(l == 0 ? input : activations_[l - 1], l), weight_value(l), bias_value(l), activations_[l],
                    l + 1 == layers ? shape_.last : nn::Activation::Relu);
}

void Mlp::record_backward(const nn::Tensor& input, const nn::Tensor& d_last, const nn::Tensor* d_input,
                          bool parameter_gradients) {
  if (shape_.only_group >= 0) throw std::logic_error("Mlp: a single-group (inference) stack has no backward pass");
  for (size_t l = activations_.size(); l-- > 0;) {
    const nn::Tensor& delta = l + 1 == activations_.size() ? d_last : deltas_[l];
    const nn::Tensor layer_input = folded(l == 0 ? input : activations_[l - 1], l);
    if (parameter_gradients)
      backend_.linear_backward_params(delta, layer_input, gradients_.gradient(weight(shape_, l)),
                                      gradients_.gradient(bias(shape_, l)));
    if (l > 0)  // through the ReLU that produced this layer's input
      backend_.linear_backward_input(delta, parameters_.value(weight(shape_, l)), folded(deltas_[l - 1], l),
                                     &layer_input);
    else if (d_input)
      backend_.linear_backward_input(delta, parameters_.value(weight(shape_, l)), folded(*d_input, l), nullptr);
  }
}

}  // namespace emovae::model
