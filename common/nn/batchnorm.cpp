#include "aben/nn/batchnorm.hpp"

#include <cmath>

namespace aben::nn {

template <typename T>
BatchNorm<T>::BatchNorm(ParamStore<T>& store, const std::string& name, Index channels, double momentum,
                        double eps)
    : name_(name), c_(channels), momentum_(momentum), eps_(eps) {
  require(channels > 0, "BatchNorm '" + name + "'", "channel count must be positive");
  require(momentum >= 0 && momentum <= 1 && eps > 0, "BatchNorm '" + name + "'",
          "momentum must be in [0, 1] and eps positive");
  gamma_ = store.add(name + ".weight", c_, 1, Init::ones());
  beta_ = store.add(name + ".bias", c_, 1, Init::zeros());
  mean_ = store.add_buffer(name + ".running_mean", c_, 1, Init::zeros());
  var_ = store.add_buffer(name + ".running_var", c_, 1, Init::ones());
}

template <typename T>
Mat<T> BatchNorm<T>::forward(const Mat<T>& x, bool training, Cache* cache) {
  const std::string where = "BatchNorm '" + name_ + "' forward";
  require_shape(x, c_, -1, where);
  const Index n = x.cols();
  Vec<T> mean, inv_std;
  if (training) {
    require(n >= 2, where, "training mode needs more than one value per channel, got " + std::to_string(n));
    mean = x.rowwise().mean();
    const Vec<T> var = (x.colwise() - mean).array().square().rowwise().mean().matrix();
    inv_std = (var.array() + static_cast<T>(eps_)).rsqrt().matrix();
    const T m = static_cast<T>(momentum_);
    auto rm = mean_.value().col(0);
    auto rv = var_.value().col(0);
    rm = (T(1) - m) * rm + m * mean;
    rv = (T(1) - m) * rv + (m * static_cast<T>(n) / static_cast<T>(n - 1)) * var;
  } else {
    mean = mean_.value().col(0);
    inv_std = (var_.value().col(0).array() + static_cast<T>(eps_)).rsqrt().matrix();
  }
  Mat<T> xhat = ((x.colwise() - mean).array().colwise() * inv_std.array()).matrix();
  Mat<T> y =
      ((xhat.array().colwise() * gamma_.value().col(0).array()).colwise() + beta_.value().col(0).array())
          .matrix();
  if (cache) {
    cache->xhat = std::move(xhat);
    cache->inv_std = std::move(inv_std);
    cache->training = training;
  }
  return y;
}

template <typename T>
Mat<T> BatchNorm<T>::backward(const Mat<T>& dy, const Cache& cache) {
  require_shape(dy, c_, cache.xhat.cols(), "BatchNorm '" + name_ + "' backward dy");
  const Index n = dy.cols();
  const Vec<T> sum_dy = dy.rowwise().sum();
  const Vec<T> sum_dy_xhat = (dy.array() * cache.xhat.array()).rowwise().sum().matrix();
  gamma_.grad().col(0) += sum_dy_xhat;
  beta_.grad().col(0) += sum_dy;
  const Vec<T> scale = (gamma_.value().col(0).array() * cache.inv_std.array()).matrix();  // (C)
  if (!cache.training) return (dy.array().colwise() * scale.array()).matrix();
  // dx = gamma * inv_std / N * (N dy - sum(dy) - xhat * sum(dy * xhat))
  const T inv_n = T(1) / static_cast<T>(n);
  Mat<T> dx = dy;
  dx.colwise() -= sum_dy * inv_n;
  dx -= (cache.xhat.array().colwise() * (sum_dy_xhat.array() * inv_n)).matrix();
  dx = (dx.array().colwise() * scale.array()).matrix();
  return dx;
}

template class BatchNorm<float>;
template class BatchNorm<double>;

}  // namespace aben::nn
