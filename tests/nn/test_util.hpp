#pragma once
// Helpers shared by the nn tests: random tensors and the random projection loss
// L = sum(R .* y), whose gradient dL/dy is R.
#include "aben/nn/rng.hpp"
#include "aben/nn/tensor.hpp"

namespace aben::nn::testing {

inline Mat<double> random_mat(Index rows, Index cols, Rng& rng, double scale = 1.0) {
  Mat<double> m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = rng.uniform(-scale, scale);
  return m;
}

inline double project(const Mat<double>& y, const Mat<double>& r) { return (y.array() * r.array()).sum(); }

inline MatMap<double> as_map(Mat<double>& m) { return MatMap<double>(m.data(), m.rows(), m.cols()); }

}  // namespace aben::nn::testing
