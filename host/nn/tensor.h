#pragma once
// A float32 matrix (or `groups` stacked matrices of one shape) living in a backend's buffer.
// Rows are `ld` floats apart, ld a multiple of 4, so kernels can read rows as vec4 texels.
// A Tensor is a view: it names memory, it owns none.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace emovae::nn {

struct Tensor {
  uint32_t buffer = UINT32_MAX;  // the owning backend's buffer id
  uint32_t offset = 0;           // first element, in floats
  uint32_t groups = 1;
  uint32_t rows = 0;
  uint32_t cols = 0;
  uint32_t ld = 0;            // floats between rows
  uint32_t group_stride = 0;  // floats between groups

  bool valid() const { return buffer != UINT32_MAX; }
  uint64_t elements() const { return uint64_t(groups) * rows * cols; }
  // Floats from the first to one past the last element touched.
  uint64_t span() const {
    if (groups == 0 || rows == 0) return 0;
    return uint64_t(groups - 1) * group_stride + uint64_t(rows - 1) * ld + cols;
  }
  std::string shape() const {
    return (groups > 1 ? std::to_string(groups) + "x" : "") + std::to_string(rows) + "x" + std::to_string(cols);
  }

  // Rows [first, first + count) of every group.
  Tensor row_range(uint32_t first, uint32_t count) const {
    if (uint64_t(first) + count > rows) throw std::out_of_range("rows " + range(first, count) + " of a " + shape() + " tensor");
    Tensor t = *this;
    t.offset += first * ld;
    t.rows = count;
    return t;
  }
  // Columns [first, first + count): offset may then not be a multiple of 4 (elementwise ops only).
  Tensor col_range(uint32_t first, uint32_t count) const {
    if (uint64_t(first) + count > cols) throw std::out_of_range("columns " + range(first, count) + " of a " + shape() + " tensor");
    Tensor t = *this;
    t.offset += first;
    t.cols = count;
    return t;
  }
  Tensor group(uint32_t g) const {
    if (g >= groups) throw std::out_of_range("group " + std::to_string(g) + " of a " + shape() + " tensor");
    Tensor t = *this;
    t.offset += g * group_stride;
    t.groups = 1;
    return t;
  }
  // Every `count` consecutive rows seen as one row of count*cols columns (only when rows lie back
  // to back): a strided 1-D convolution over frames is then a linear layer over the folded rows.
  Tensor fold_rows(uint32_t count) const {
    if (count == 0 || groups != 1 || ld != cols || rows % count != 0)
      throw std::invalid_argument("the rows of a " + shape() + " tensor (ld " + std::to_string(ld) +
                                  ") cannot be folded by " + std::to_string(count));
    Tensor t = *this;
    t.rows = rows / count;
    t.cols = cols * count;
    t.ld = t.cols;
    t.group_stride = t.rows * t.ld;
    return t;
  }
  // The reverse: each row seen as `count` consecutive rows of cols / count
  // columns (only when rows lie back to back): a layer that writes `count` frames per row (an
  // upsampling by count) gives rows of frames.
  Tensor unfold_rows(uint32_t count) const {
    if (count == 0 || groups != 1 || ld != cols || cols % count != 0)
      throw std::invalid_argument("the rows of a " + shape() + " tensor (ld " + std::to_string(ld) +
                                  ") cannot be unfolded by " + std::to_string(count));
    Tensor t = *this;
    t.rows = rows * count;
    t.cols = cols / count;
    t.ld = t.cols;
    t.group_stride = t.rows * t.ld;
    return t;
  }
  // The groups seen as one matrix of groups*rows rows (only when they lie back to back).
  Tensor flatten_groups() const {
    if (groups > 1 && group_stride != rows * ld)
      throw std::invalid_argument("the groups of a " + shape() + " tensor are not contiguous");
    Tensor t = *this;
    t.rows = groups * rows;
    t.groups = 1;
    t.group_stride = t.rows * ld;
    return t;
  }

 private:
  static std::string range(uint32_t first, uint32_t count) {
    return "[" + std::to_string(first) + ", " + std::to_string(first + count) + ")";
  }
};

inline uint32_t padded_ld(uint32_t cols) { return (cols + 3) / 4 * 4; }

// The most floats a tensor's buffer holds: element indices are 32-bit in every kernel.
constexpr uint64_t kMaxTensorFloats = (uint64_t(1) << 32) - 4;

}  // namespace emovae::nn
