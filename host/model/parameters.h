#pragma once
// All trainable tensors of a model in one flat buffer (so Adam is one dispatch over all of
// them), with gradients and Adam's moments in buffers of the same layout. Each parameter is a
// view into the flat buffer, starting on a multiple of 4 floats.
#include <map>
#include <string>
#include <vector>

#include "host/nn/allocations.h"
#include "host/nn/backend.h"

namespace emovae::model {

struct ParameterSpec {
  std::string name;
  uint32_t groups, rows, cols;
  uint32_t fan_in;  // for the initial values: U(-1/sqrt(fan_in), 1/sqrt(fan_in)), as PyTorch's nn.Linear
};

class ParameterSet {
 public:
  ParameterSet(nn::Backend& backend, std::vector<ParameterSpec> specs);

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  nn::Tensor value(const std::string& name) const { return view(values_, name); }
  nn::Tensor gradient(const std::string& name) const { return view(gradients_, name); }
  const nn::Tensor& flat_values() const { return values_; }
  const nn::Tensor& flat_gradients() const { return gradients_; }
  const nn::Tensor& flat_m() const { return m_; }
  const nn::Tensor& flat_v() const { return v_; }
  size_t count() const;  // trainable floats, padding excluded

  void initialize(uint64_t seed);  // and zero moments
  // Adam's moments to zero: an optimiser that starts afresh on values trained by another.
  void reset_moments();
  // Dense host copies (group, row, column order) of values, m or v, by parameter name.
  enum class Slot { Value, AdamM, AdamV };
  std::map<std::string, std::vector<float>> read(Slot slot) const;
  void write(Slot slot, const std::map<std::string, std::vector<float>>& tensors);

 private:
  nn::Tensor view(const nn::Tensor& flat, const std::string& name) const;
  nn::Tensor slot_tensor(Slot slot) const;
  nn::Backend& backend_;
  std::vector<ParameterSpec> specs_;
  std::map<std::string, nn::Tensor> layout_;  // offsets within the flat buffer
  nn::Allocations memory_;
  nn::Tensor values_, gradients_, m_, v_;
};

}  // namespace emovae::model
