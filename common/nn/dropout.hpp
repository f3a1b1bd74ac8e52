#pragma once
// Inverted dropout: in training, each element is kept with probability 1 - p and scaled by
// 1 / (1 - p); in inference it is the identity. The mask comes from the layer's own splitmix64
// stream, so a run is reproducible from the seed (and the order of calls).
// backward(dy, cache) = dy .* mask (dy itself when the forward was in inference mode).
#include <cstdint>

#include "aben/nn/rng.hpp"
#include "aben/nn/tensor.hpp"

namespace aben::nn {

template <typename T>
class Dropout {
 public:
  struct Cache {
    Mat<T> mask;  // same shape as x: 0 or 1 / (1 - p); empty in inference mode
  };

  // Throws std::invalid_argument unless 0 <= p < 1.
  explicit Dropout(double p, std::uint64_t seed = 1);

  Mat<T> forward(const Mat<T>& x, bool training, Cache* cache = nullptr);
  Mat<T> backward(const Mat<T>& dy, const Cache& cache) const;

  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }
  double p() const { return p_; }

 private:
  double p_;
  Rng rng_;
};

}  // namespace aben::nn
