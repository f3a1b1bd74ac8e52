#pragma once
// Fully connected layer: y = W x + b, x (in, B) -> y (out, B).
// Contract: forward(x, &cache) stores what backward needs (a copy of x) in the caller's cache
// object, so one layer can run many times (e.g. once per decoding step) with one cache per call;
// forward(x) without a cache is inference. backward(dy, cache) ACCUMULATES dW += dy x^T and
// db += sum_b dy into the store's gradient buffer and returns dx = W^T dy.
#include <string>

#include "aben/nn/params.hpp"

namespace aben::nn {

template <typename T>
class Linear {
 public:
  struct Cache {
    Mat<T> x;  // (in, B)
  };

  Linear(ParamStore<T>& store, const std::string& name, Index in_features, Index out_features,
         bool bias = true);

  Mat<T> forward(const Mat<T>& x, Cache* cache = nullptr) const;
  Mat<T> backward(const Mat<T>& dy, const Cache& cache);

  Index in_features() const { return in_; }
  Index out_features() const { return out_; }
  const Param<T>& weight() const { return w_; }  // (out, in)
  const Param<T>& bias() const { return b_; }    // (out, 1); invalid() when built without bias

 private:
  std::string name_;
  Index in_, out_;
  Param<T> w_;  // (out, in)
  Param<T> b_;  // (out, 1)
};

}  // namespace aben::nn
