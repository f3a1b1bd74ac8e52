#include "aben/nn/linear.hpp"

#include "aben/nn/gemm.hpp"

namespace aben::nn {

template <typename T>
Linear<T>::Linear(ParamStore<T>& store, const std::string& name, Index in_features, Index out_features,
                  bool bias)
    : name_(name), in_(in_features), out_(out_features) {
  require(in_features > 0 && out_features > 0, "Linear '" + name + "'", "sizes must be positive");
  w_ = store.add(name + ".weight", out_, in_, Init::fan_in_uniform(in_));
  if (bias) b_ = store.add(name + ".bias", out_, 1, Init::fan_in_uniform(in_));
}

template <typename T>
Mat<T> Linear<T>::forward(const Mat<T>& x, Cache* cache) const {
  require_shape(x, in_, -1, "Linear '" + name_ + "' forward input");
  Mat<T> y(out_, x.cols());
  gemm<T>(w_.value(), false, x, false, y);
  if (b_.valid()) y.colwise() += b_.value().col(0);
  if (cache) cache->x = x;
  return y;
}

template <typename T>
Mat<T> Linear<T>::backward(const Mat<T>& dy, const Cache& cache) {
  require_shape(dy, out_, cache.x.cols(), "Linear '" + name_ + "' backward dy");
  gemm<T>(dy, false, cache.x, true, w_.grad(), T(1), T(1));
  if (b_.valid()) b_.grad().col(0) += dy.rowwise().sum();
  Mat<T> dx(in_, dy.cols());
  gemm<T>(w_.value(), true, dy, false, dx);
  return dx;
}

template class Linear<float>;
template class Linear<double>;

}  // namespace aben::nn
