#pragma once
// A stack of fully connected layers, ReLU between them and an optional tanh at the end,
// possibly `groups` stacks of one shape side by side (the content and the style encoder): each
// layer of all groups is one batched dispatch. A layer may read `fold` consecutive rows of its
// input as one row (Tensor::fold_rows): over rows that are consecutive frames, a convolution over
// time with stride and width `fold`, so a stack of folds reads windows of frames (the critic).
// Records its forward and backward into the open plan; owns the activations of one batch size.
#include <string>
#include <vector>

#include "host/model/parameters.h"
#include "host/nn/allocations.h"

namespace emovae::model {

struct MlpShape {
  std::string name;               // parameter prefix, e.g. "encoders"
  uint32_t groups = 1;
  std::vector<uint32_t> sizes;    // input, hidden..., output
  nn::Activation last = nn::Activation::None;
  int only_group = -1;            // >= 0: run that one group of stacked parameters (inference)
  std::vector<uint32_t> folds;    // by layer: input rows read as one row (empty: 1 for every layer)
  uint32_t fold(size_t layer) const { return folds.empty() ? 1 : folds[layer]; }
  uint32_t layer_inputs(size_t layer) const { return fold(layer) * sizes[layer]; }
};

std::vector<ParameterSpec> mlp_parameters(const MlpShape& shape);

class Mlp {
 public:
  // `gradients`: where record_backward writes the parameter gradients (a set of the same
  // parameters; null: `parameters`' own). A second pass through the same weights in one step
  // writes into its own set, which the step then adds into the first.
  Mlp(nn::Backend& backend, const ParameterSet& parameters, MlpShape shape, uint32_t rows,
      const ParameterSet* gradients = nullptr);

  // input [groups, rows, sizes[0]] -> output() [groups, rows / (product of folds), sizes.back()].
  void record_forward(const nn::Tensor& input);
  // d_last: gradient of the loss with respect to the last layer's pre-activation. Writes, with
  // `parameter_gradients`, every parameter gradient, and, when given, the gradient with respect
  // to the input (a frozen stack that only passes gradients through needs no parameter's).
  void record_backward(const nn::Tensor& input, const nn::Tensor& d_last, const nn::Tensor* d_input,
                       bool parameter_gradients = true);
  const nn::Tensor& output() const { return activations_.back(); }
  const nn::Tensor& activation(size_t layer) const { return activations_[layer]; }  // after its activation

 private:
  nn::Tensor folded(const nn::Tensor& t, size_t layer) const;  // as layer `layer` reads it
  nn::Tensor weight_value(size_t layer) const;
  nn::Tensor bias_value(size_t layer) const;
  nn::Backend& backend_;
  const ParameterSet& parameters_;
  const ParameterSet& gradients_;
  MlpShape shape_;
  nn::Allocations memory_;               // the activations and deltas
  std::vector<nn::Tensor> activations_;  // outputs of each layer (after its activation)
  std::vector<nn::Tensor> deltas_;       // gradients w.r.t. the pre-activations of layers 0..n-2
};

}  // namespace emovae::model
