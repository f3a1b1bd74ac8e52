#include "aben/nn/pooling.hpp"

#include <string>

namespace aben::nn {
namespace {
Index batch_of(Index cols, Index pixels, const char* where) {
  require(pixels > 0 && cols % pixels == 0, where,
          std::to_string(cols) + " columns are not a multiple of " + std::to_string(pixels) + " pixels");
  return cols / pixels;
}
}  // namespace

template <typename T>
Mat<T> global_avg_pool_forward(const Mat<T>& x, Index pixels) {
  const Index batch = batch_of(x.cols(), pixels, "global_avg_pool_forward");
  Mat<T> y(x.rows(), batch);
  const T inv = T(1) / static_cast<T>(pixels);
  for (Index b = 0; b < batch; ++b) y.col(b) = x.middleCols(b * pixels, pixels).rowwise().sum() * inv;
  return y;
}
template <typename T>
Mat<T> global_avg_pool_backward(const Mat<T>& dy, Index pixels) {
  require(pixels > 0, "global_avg_pool_backward", "pixel count must be positive");
  Mat<T> dx(dy.rows(), dy.cols() * pixels);
  const T inv = T(1) / static_cast<T>(pixels);
  for (Index b = 0; b < dy.cols(); ++b) dx.middleCols(b * pixels, pixels).colwise() = dy.col(b) * inv;
  return dx;
}

Spatial avg_pool2d_output(Spatial in, Index kernel, Index stride) {
  require(kernel > 0 && stride > 0 && in.h >= kernel && in.w >= kernel, "avg_pool2d",
          "input " + std::to_string(in.h) + "x" + std::to_string(in.w) + " is smaller than the " +
              std::to_string(kernel) + "x" + std::to_string(kernel) + " kernel");
  return {(in.h - kernel) / stride + 1, (in.w - kernel) / stride + 1};
}

template <typename T>
Mat<T> avg_pool2d_forward(const Mat<T>& x, Spatial in, Index kernel, Index stride) {
  const Spatial out = avg_pool2d_output(in, kernel, stride);
  const Index batch = batch_of(x.cols(), in.pixels(), "avg_pool2d_forward");
  Mat<T> y = Mat<T>::Zero(x.rows(), out.pixels() * batch);
  const T inv = T(1) / static_cast<T>(kernel * kernel);
  for (Index b = 0; b < batch; ++b)
    for (Index oy = 0; oy < out.h; ++oy)
      for (Index ox = 0; ox < out.w; ++ox) {
        auto dst = y.col(b * out.pixels() + oy * out.w + ox);
        for (Index ky = 0; ky < kernel; ++ky)
          for (Index kx = 0; kx < kernel; ++kx)
            dst += x.col(b * in.pixels() + (oy * stride + ky) * in.w + ox * stride + kx);
        dst *= inv;
      }
  return y;
}

template <typename T>
Mat<T> avg_pool2d_backward(const Mat<T>& dy, Spatial in, Index kernel, Index stride) {
  const Spatial out = avg_pool2d_output(in, kernel, stride);
  const Index batch = batch_of(dy.cols(), out.pixels(), "avg_pool2d_backward");
  Mat<T> dx = Mat<T>::Zero(dy.rows(), in.pixels() * batch);
  const T inv = T(1) / static_cast<T>(kernel * kernel);
  for (Index b = 0; b < batch; ++b)
    for (Index oy = 0; oy < out.h; ++oy)
      for (Index ox = 0; ox < out.w; ++ox) {
        const auto src = dy.col(b * out.pixels() + oy * out.w + ox);
        for (Index ky = 0; ky < kernel; ++ky)
          for (Index kx = 0; kx < kernel; ++kx)
            dx.col(b * in.pixels() + (oy * stride + ky) * in.w + ox * stride + kx) += src * inv;
      }
  return dx;
}

template <typename T>
Mat<T> add_per_sample(const Mat<T>& x, const Mat<T>& v, Index pixels) {
  const Index batch = batch_of(x.cols(), pixels, "add_per_sample");
  require_shape(v, x.rows(), batch, "add_per_sample per-sample vector");
  Mat<T> y = x;
  for (Index b = 0; b < batch; ++b) y.middleCols(b * pixels, pixels).colwise() += v.col(b);
  return y;
}

template <typename T>
Mat<T> sum_pixels(const Mat<T>& x, Index pixels) {
  const Index batch = batch_of(x.cols(), pixels, "sum_pixels");
  Mat<T> y(x.rows(), batch);
  for (Index b = 0; b < batch; ++b) y.col(b) = x.middleCols(b * pixels, pixels).rowwise().sum();
  return y;
}

template <typename T>
Mat<T> scale_columns(const Mat<T>& x, const Mat<T>& a) {
  require_shape(a, 1, x.cols(), "scale_columns attention");
  return (x.array().rowwise() * a.row(0).array()).matrix();
}

template <typename T>
void scale_columns_backward(const Mat<T>& dy, const Mat<T>& x, const Mat<T>& a, Mat<T>* dx, Mat<T>* da) {
  require_shape(dy, x.rows(), x.cols(), "scale_columns_backward dy");
  require_shape(a, 1, x.cols(), "scale_columns_backward attention");
  if (dx) *dx = (dy.array().rowwise() * a.row(0).array()).matrix();
  if (da) *da = (dy.array() * x.array()).colwise().sum().matrix();
}

#define ABEN_NN_INSTANTIATE(T)                                                  \
  template Mat<T> global_avg_pool_forward<T>(const Mat<T>&, Index);             \
  template Mat<T> global_avg_pool_backward<T>(const Mat<T>&, Index);            \
  template Mat<T> avg_pool2d_forward<T>(const Mat<T>&, Spatial, Index, Index);  \
  template Mat<T> avg_pool2d_backward<T>(const Mat<T>&, Spatial, Index, Index); \
  template Mat<T> add_per_sample<T>(const Mat<T>&, const Mat<T>&, Index);       \
  template Mat<T> sum_pixels<T>(const Mat<T>&, Index);                          \
  template Mat<T> scale_columns<T>(const Mat<T>&, const Mat<T>&);               \
  template void scale_columns_backward<T>(const Mat<T>&, const Mat<T>&, const Mat<T>&, Mat<T>*, Mat<T>*);
ABEN_NN_INSTANTIATE(float)
ABEN_NN_INSTANTIATE(double)
#undef ABEN_NN_INSTANTIATE

}  // namespace aben::nn
