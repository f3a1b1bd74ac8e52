#pragma once
// Pooling and per-sample broadcasts on the (C, P*B) feature-map layout, P = H*W pixels (or the
// length L of a 1-D sequence). All are free functions: their backward needs only shapes (and,
// for the products, the forward inputs the caller already holds).
#include "aben/nn/tensor.hpp"

namespace aben::nn {

// Global average pooling: (C, P*B) -> (C, B); backward spreads dy / P over the pixels.
template <typename T>
Mat<T> global_avg_pool_forward(const Mat<T>& x, Index pixels);
template <typename T>
Mat<T> global_avg_pool_backward(const Mat<T>& dy, Index pixels);

// Average pooling, kernel k, stride s, no padding, floor: (C, H*W*B) -> (C, Ho*Wo*B) with
// Ho = (H - k) / s + 1. (ABEN: 2x2 pooling of the 7x7 backbone map.)
Spatial avg_pool2d_output(Spatial in, Index kernel = 2, Index stride = 2);
template <typename T>
Mat<T> avg_pool2d_forward(const Mat<T>& x, Spatial in, Index kernel = 2, Index stride = 2);
template <typename T>
Mat<T> avg_pool2d_backward(const Mat<T>& dy, Spatial in, Index kernel = 2, Index stride = 2);

// y = x + v broadcast over the pixels of each sample: x (C, P*B), v (C, B). (ABEN's VAB:
// z = v_f + P(h).) dL/dx = dy; dL/dv = sum_pixels(dy, P).
template <typename T>
Mat<T> add_per_sample(const Mat<T>& x, const Mat<T>& v, Index pixels);
// (C, P*B) -> (C, B), the sum over each sample's pixels.
template <typename T>
Mat<T> sum_pixels(const Mat<T>& x, Index pixels);

// y = x .* a with a (1, N) broadcast over the C rows of x (C, N): an attention map over pixels
// or over the N context positions. (ABEN: att * v_f; the LAB's (1 + a_k) * c_k.)
template <typename T>
Mat<T> scale_columns(const Mat<T>& x, const Mat<T>& a);
// Backward of scale_columns: dx = dy .* a (broadcast), da = column sums of dy .* x.
template <typename T>
void scale_columns_backward(const Mat<T>& dy, const Mat<T>& x, const Mat<T>& a, Mat<T>* dx, Mat<T>* da);

}  // namespace aben::nn
