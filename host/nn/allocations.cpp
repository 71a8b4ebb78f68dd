#include "host/nn/allocations.h"

namespace emovae::nn {

Allocations::~Allocations() {
  // A tensor that a plan owned elsewhere still uses is refused by free(); it then stays
  // allocated until the backend goes, rather than ending the program from a destructor.
  for (PlanId plan : plans_) try {
      backend_.free(plan);
    } catch (const std::exception&) {
    }
  for (const Tensor& t : tensors_) try {
      backend_.free(t);
    } catch (const std::exception&) {
    }
}

Tensor Allocations::alloc(uint32_t groups, uint32_t rows, uint32_t cols, HostAccess access) {
  tensors_.push_back(backend_.alloc(groups, rows, cols, access));
  return tensors_.back();
}

PlanId Allocations::end_plan() {
  plans_.push_back(backend_.end_plan());
  return plans_.back();
}

}  // namespace emovae::nn
