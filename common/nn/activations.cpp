#include "aben/nn/activations.hpp"

namespace aben::nn {

namespace {
template <typename Derived>
void require_same(const Eigen::EigenBase<Derived>& dy, Index rows, Index cols, const char* where) {
  require_shape(dy, rows, cols, where);
}
}  // namespace

template <typename T>
Mat<T> relu_forward(const Mat<T>& x) {
  return x.cwiseMax(T(0));
}
template <typename T>
Mat<T> relu_backward(const Mat<T>& dy, const Mat<T>& y) {
  require_same(dy, y.rows(), y.cols(), "relu_backward dy");
  return (y.array() > T(0)).select(dy, T(0));
}

template <typename T>
Mat<T> sigmoid_forward(const Mat<T>& x) {
  return (T(1) / (T(1) + (-x.array()).exp())).matrix();
}
template <typename T>
Mat<T> sigmoid_backward(const Mat<T>& dy, const Mat<T>& y) {
  require_same(dy, y.rows(), y.cols(), "sigmoid_backward dy");
  return (dy.array() * y.array() * (T(1) - y.array())).matrix();
}

template <typename T>
Mat<T> tanh_forward(const Mat<T>& x) {
  return x.array().tanh().matrix();
}
template <typename T>
Mat<T> tanh_backward(const Mat<T>& dy, const Mat<T>& y) {
  require_same(dy, y.rows(), y.cols(), "tanh_backward dy");
  return (dy.array() * (T(1) - y.array().square())).matrix();
}

template <typename T>
Mat<T> log_softmax(const Mat<T>& logits) {
  Mat<T> out(logits.rows(), logits.cols());
  for (Index j = 0; j < logits.cols(); ++j) {
    const T mx = logits.col(j).maxCoeff();
    const T lse = mx + std::log((logits.col(j).array() - mx).exp().sum());
    out.col(j) = logits.col(j).array() - lse;
  }
  return out;
}
template <typename T>
Mat<T> softmax(const Mat<T>& logits) {
  Mat<T> out(logits.rows(), logits.cols());
  for (Index j = 0; j < logits.cols(); ++j) {
    const T mx = logits.col(j).maxCoeff();
    out.col(j) = (logits.col(j).array() - mx).exp();
    out.col(j) /= out.col(j).sum();
  }
  return out;
}

#define ABEN_NN_INSTANTIATE(T)                                       \
  template Mat<T> relu_forward<T>(const Mat<T>&);                    \
  template Mat<T> relu_backward<T>(const Mat<T>&, const Mat<T>&);    \
  template Mat<T> sigmoid_forward<T>(const Mat<T>&);                 \
  template Mat<T> sigmoid_backward<T>(const Mat<T>&, const Mat<T>&); \
  template Mat<T> tanh_forward<T>(const Mat<T>&);                    \
  template Mat<T> tanh_backward<T>(const Mat<T>&, const Mat<T>&);    \
  template Mat<T> softmax<T>(const Mat<T>&);                         \
  template Mat<T> log_softmax<T>(const Mat<T>&);
ABEN_NN_INSTANTIATE(float)
ABEN_NN_INSTANTIATE(double)
#undef ABEN_NN_INSTANTIATE

}  // namespace aben::nn
