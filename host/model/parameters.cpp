#include "host/model/parameters.h"

#include <cmath>
#include <random>
#include <stdexcept>

namespace emovae::model {

ParameterSet::ParameterSet(nn::Backend& backend, std::vector<ParameterSpec> specs)
    : backend_(backend), specs_(std::move(specs)), memory_(backend) {
  uint32_t offset = 0;
  for (const auto& s : specs_) {
    nn::Tensor t;
    t.offset = offset;
    t.groups = s.groups;
    t.rows = s.rows;
    t.cols = s.cols;
    t.ld = nn::padded_ld(s.cols);
    t.group_stride = s.rows * t.ld;
    layout_[s.name] = t;
    offset += s.groups * t.group_stride;
  }
  values_ = memory_.alloc(1, offset);
  gradients_ = memory_.alloc(1, offset);
  m_ = memory_.alloc(1, offset);
  v_ = memory_.alloc(1, offset);
}

nn::Tensor ParameterSet::view(const nn::Tensor& flat, const std::string& name) const {
  auto it = layout_.find(name);
  if (it == layout_.end()) throw std::out_of_range("no parameter named '" + name + "'");
  nn::Tensor t = it->second;
  t.buffer = flat.buffer;
  t.offset += flat.offset;
  return t;
}

size_t ParameterSet::count() const {
  size_t n = 0;
  for (const auto& s : specs_) n += size_t(s.groups) * s.rows * s.cols;
  return n;
}

void ParameterSet::initialize(uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (const auto& s : specs_) {
    const float bound = 1.0f / std::sqrt(float(s.fan_in));
    std::uniform_real_distribution<float> dist(-bound, bound);
    std::vector<float> values(size_t(s.groups) * s.rows * s.cols);
    for (auto& v : values) v = dist(rng);
    backend_.write(value(s.name), values);
  }
  reset_moments();
}

void ParameterSet::reset_moments() {
  std::vector<float> zeros(m_.elements(), 0.0f);
  backend_.write(m_, zeros);
  backend_.write(v_, zeros);
}

nn::Tensor ParameterSet::slot_tensor(Slot slot) const {
  return slot == Slot::Value ? values_ : slot == Slot::AdamM ? m_ : v_;
}

std::map<std::string, std::vector<float>> ParameterSet::read(Slot slot) const {
  std::map<std::string, std::vector<float>> out;
  for (const auto& s : specs_) out[s.name] = backend_.read(view(slot_tensor(slot), s.name));
  return out;
}

void ParameterSet::write(Slot slot, const std::map<std::string, std::vector<float>>& tensors) {
  for (const auto& s : specs_) {
    auto it = tensors.find(s.name);
    if (it == tensors.end()) throw std::runtime_error("tensor '" + s.name + "' is missing");
    backend_.write(view(slot_tensor(slot), s.name), it->second);
  }
}

}  // namespace emovae::model
