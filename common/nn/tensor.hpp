#pragma once
// The one storage convention of aben::nn (see common/nn/README.md):
//   * Every tensor is an Eigen column-major matrix, Mat<T>.
//   * Vectors: (features, B) — ONE COLUMN PER SAMPLE.
//   * Feature maps: (C, H*W*B) — channels are rows; column b*H*W + y*W + x holds pixel (y, x) of
//     sample b, so a 1x1 convolution is one GEMM and a kxk convolution is im2col + one GEMM.
//   * 1-D sequences (Conv1d, the LAB's linguistic context): (C, L*B), column b*L + t.
//   * A sequence of vectors over time (LSTM): std::vector<Mat<T>>, one (features, B) per step.
#include <Eigen/Core>
#include <sstream>
#include <stdexcept>
#include <string>

namespace aben::nn {

using Index = Eigen::Index;

template <typename T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
template <typename T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using MatMap = Eigen::Map<Mat<T>>;
template <typename T>
using ConstMatMap = Eigen::Map<const Mat<T>>;
// Any column-major block with unit inner stride (a Mat, a Map, leftCols/middleCols/topRows ...).
template <typename T>
using ConstMatRef = Eigen::Ref<const Mat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MatRef = Eigen::Ref<Mat<T>, 0, Eigen::OuterStride<>>;

// Height and width of a feature map; the batch size is implied by the column count.
struct Spatial {
  Index h = 1, w = 1;
  Index pixels() const { return h * w; }
  friend bool operator==(const Spatial&, const Spatial&) = default;
};

template <typename Derived>
std::string shape_of(const Eigen::EigenBase<Derived>& m) {
  // Appended, not "(" + ...: GCC 12 warns falsely on that form (-Wrestrict, PR 105651).
  std::string shape = "(";
  shape += std::to_string(m.rows());
  shape += ", ";
  shape += std::to_string(m.cols());
  shape += ')';
  return shape;
}

// Throws std::invalid_argument("<where>: <what>") when `ok` is false.
inline void require(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw std::invalid_argument(where + ": " + what);
}

// Throws naming `where` unless m is (rows, cols); -1 accepts any extent.
template <typename Derived>
void require_shape(const Eigen::EigenBase<Derived>& m, Index rows, Index cols, const std::string& where) {
  if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols)) {
    std::ostringstream s;
    s << where << ": expected shape (" << (rows >= 0 ? std::to_string(rows) : "*") << ", "
      << (cols >= 0 ? std::to_string(cols) : "*") << "), got " << shape_of(m);
    throw std::invalid_argument(s.str());
  }
}

}  // namespace aben::nn
