#include "aben/nn/dropout.hpp"

#include <string>

namespace aben::nn {

template <typename T>
Dropout<T>::Dropout(double p, std::uint64_t seed) : p_(p), rng_(seed) {
  require(p >= 0.0 && p < 1.0, "Dropout", "probability must be in [0, 1), got " + std::to_string(p));
}

template <typename T>
Mat<T> Dropout<T>::forward(const Mat<T>& x, bool training, Cache* cache) {
  if (!training || p_ == 0.0) {
    if (cache) cache->mask.resize(0, 0);
    return x;
  }
  Mat<T> mask(x.rows(), x.cols());
  const T keep = static_cast<T>(1.0 / (1.0 - p_));
  for (Index i = 0; i < mask.size(); ++i) mask.data()[i] = rng_.uniform() < p_ ? T(0) : keep;
  Mat<T> y = (x.array() * mask.array()).matrix();
  if (cache) cache->mask = std::move(mask);
  return y;
}

template <typename T>
Mat<T> Dropout<T>::backward(const Mat<T>& dy, const Cache& cache) const {
  if (cache.mask.size() == 0) return dy;
  require_shape(dy, cache.mask.rows(), cache.mask.cols(), "Dropout backward dy");
  return (dy.array() * cache.mask.array()).matrix();
}

template class Dropout<float>;
template class Dropout<double>;

}  // namespace aben::nn
