#pragma once
// The backend memory of one object: tensors allocated and plans recorded through it are freed
// when it is destroyed, plans first. Members that own it are declared after the members whose
// tensors its plans use (destroyed first), so that a plan never outlives a tensor it reads.
#include <vector>

#include "host/nn/backend.h"

namespace emovae::nn {

class Allocations {
 public:
  explicit Allocations(Backend& backend) : backend_(backend) {}
  ~Allocations();
  Allocations(const Allocations&) = delete;
  Allocations& operator=(const Allocations&) = delete;

  Tensor alloc(uint32_t groups, uint32_t rows, uint32_t cols, HostAccess access = HostAccess::Setup);
  Tensor alloc(uint32_t rows, uint32_t cols, HostAccess access = HostAccess::Setup) { return alloc(1, rows, cols, access); }
  PlanId end_plan();  // the backend's end_plan(), the plan owned here

 private:
  Backend& backend_;
  std::vector<Tensor> tensors_;
  std::vector<PlanId> plans_;
};

}  // namespace emovae::nn
