#pragma once
// Element-wise activations. Contract: forward returns y; backward takes dL/dy and the forward
// OUTPUT y (the caller keeps it: it is the cache) and returns dL/dx. Shapes are free.
//   relu:    y = max(x, 0),        dx = dy * [y > 0]
//   sigmoid: y = 1 / (1 + e^-x),   dx = dy * y * (1 - y)
//   tanh:    y = tanh(x),          dx = dy * (1 - y^2)
// softmax / log_softmax work column by column (one distribution per sample).
#include "aben/nn/tensor.hpp"

namespace aben::nn {

template <typename T>
Mat<T> relu_forward(const Mat<T>& x);
template <typename T>
Mat<T> relu_backward(const Mat<T>& dy, const Mat<T>& y);

template <typename T>
Mat<T> sigmoid_forward(const Mat<T>& x);
template <typename T>
Mat<T> sigmoid_backward(const Mat<T>& dy, const Mat<T>& y);

template <typename T>
Mat<T> tanh_forward(const Mat<T>& x);
template <typename T>
Mat<T> tanh_backward(const Mat<T>& dy, const Mat<T>& y);

template <typename T>
Mat<T> softmax(const Mat<T>& logits);
template <typename T>
Mat<T> log_softmax(const Mat<T>& logits);

}  // namespace aben::nn
