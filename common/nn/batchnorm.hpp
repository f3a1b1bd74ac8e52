#pragma once
// Batch normalisation over ROWS (features or channels): statistics per row over every column.
// That one rule covers both cases of the storage convention:
//   1-D (features, B)          — BatchNorm1d over a batch of vectors,
//   2-D (C, H*W*B) / (C, L*B)  — BatchNorm2d over channels / BatchNorm1d over a sequence.
// training = true: batch statistics (biased variance for normalising), running statistics
//   updated as running = (1 - momentum) * running + momentum * batch (unbiased variance);
// training = false: running statistics. y = gamma * (x - mean) / sqrt(var + eps) + beta.
// Parameters "<name>.weight" (gamma), "<name>.bias" (beta); buffers "<name>.running_mean",
// "<name>.running_var" (non-trainable, saved in checkpoints).
// backward ACCUMULATES dgamma, dbeta and returns dx (the full batch-statistics gradient in
// training mode, dy * gamma / sqrt(running_var + eps) in inference mode).
#include <string>

#include "aben/nn/params.hpp"

namespace aben::nn {

template <typename T>
class BatchNorm {
 public:
  struct Cache {
    Mat<T> xhat;     // (C, N) normalised input
    Vec<T> inv_std;  // (C) 1 / sqrt(var + eps) used in forward
    bool training = true;
  };

  BatchNorm(ParamStore<T>& store, const std::string& name, Index channels, double momentum = 0.1,
            double eps = 1e-5);

  // Not const: training mode updates the running statistics.
  Mat<T> forward(const Mat<T>& x, bool training, Cache* cache = nullptr);
  Mat<T> backward(const Mat<T>& dy, const Cache& cache);

  Index channels() const { return c_; }
  const Param<T>& weight() const { return gamma_; }       // (C, 1)
  const Param<T>& bias() const { return beta_; }          // (C, 1)
  const Param<T>& running_mean() const { return mean_; }  // (C, 1) buffer
  const Param<T>& running_var() const { return var_; }    // (C, 1) buffer

 private:
  std::string name_;
  Index c_;
  double momentum_, eps_;
  Param<T> gamma_, beta_;  // (C, 1)
  Param<T> mean_, var_;    // (C, 1) running statistics
};

}  // namespace aben::nn
