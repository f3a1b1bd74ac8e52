#include "aben/nn/adam.hpp"

#include <cmath>

namespace aben::nn {

template <typename T>
Adam<T>::Adam(ParamStore<T>& store, const AdamOptions& options) : store_(store), opt_(options) {
  require(options.lr > 0 && options.beta1 >= 0 && options.beta1 < 1 && options.beta2 >= 0 &&
              options.beta2 < 1 && options.eps > 0 && options.weight_decay >= 0,
          "Adam", "needs lr > 0, 0 <= beta1, beta2 < 1, eps > 0, weight_decay >= 0");
}

template <typename T>
void Adam<T>::step() {
  ++t_;
  const Index n = store_.size();
  if (n == 0) return;
  const double bc1 = 1.0 - std::pow(opt_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(opt_.beta2, static_cast<double>(t_));
  const T b1 = static_cast<T>(opt_.beta1), b2 = static_cast<T>(opt_.beta2);
  const T step_size = static_cast<T>(opt_.lr / bc1);
  const T inv_sqrt_bc2 = static_cast<T>(1.0 / std::sqrt(bc2));
  const T eps = static_cast<T>(opt_.eps), wd = static_cast<T>(opt_.weight_decay);
  auto p = MatMap<T>(store_.values(), n, 1).array();
  auto m = MatMap<T>(store_.adam_m(), n, 1).array();
  auto v = MatMap<T>(store_.adam_v(), n, 1).array();
  const auto g0 = MatMap<T>(store_.grads(), n, 1).array();
  if (wd > T(0)) {
    const Mat<T> g = (g0 + wd * p).matrix();
    m = b1 * m + (T(1) - b1) * g.array();
    v = b2 * v + (T(1) - b2) * g.array().square();
  } else {
    m = b1 * m + (T(1) - b1) * g0;
    v = b2 * v + (T(1) - b2) * g0.square();
  }
  p -= step_size * m / (v.sqrt() * inv_sqrt_bc2 + eps);
}

template <typename T>
double clip_grad_norm(ParamStore<T>& store, double max_norm) {
  require(max_norm > 0, "clip_grad_norm", "max_norm must be positive");
  const double norm = store.grad_norm();
  if (std::isfinite(norm) && norm > max_norm) {
    MatMap<T>(store.grads(), store.size(), 1) *= static_cast<T>(max_norm / (norm + 1e-12));
  }
  return norm;
}

template class Adam<float>;
template class Adam<double>;
template double clip_grad_norm<float>(ParamStore<float>&, double);
template double clip_grad_norm<double>(ParamStore<double>&, double);

}  // namespace aben::nn
