#include "aben/nn/conv.hpp"

#include <cstring>

#include "aben/nn/gemm.hpp"

namespace aben::nn {

template <typename T>
void im2col(const Mat<T>& x, Index channels, Spatial in, Index kh, Index kw, Index stride, Index pad_h,
            Index pad_w, Spatial out, Mat<T>& cols) {
  const Index pixels_in = in.pixels(), pixels_out = out.pixels();
  const Index batch = x.cols() / pixels_in;
  cols.resize(kh * kw * channels, pixels_out * batch);
  const T* src = x.data();
  T* dst = cols.data();
  const Index rows = cols.rows();
  for (Index b = 0; b < batch; ++b) {
    for (Index oy = 0; oy < out.h; ++oy) {
      for (Index ox = 0; ox < out.w; ++ox) {
        T* col = dst + (b * pixels_out + oy * out.w + ox) * rows;
        for (Index ky = 0; ky < kh; ++ky) {
          const Index iy = oy * stride - pad_h + ky;
          for (Index kx = 0; kx < kw; ++kx) {
            const Index ix = ox * stride - pad_w + kx;
            T* seg = col + (ky * kw + kx) * channels;
            if (iy < 0 || iy >= in.h || ix < 0 || ix >= in.w) {
              std::memset(static_cast<void*>(seg), 0, static_cast<std::size_t>(channels) * sizeof(T));
            } else {
              std::memcpy(seg, src + (b * pixels_in + iy * in.w + ix) * channels,
                          static_cast<std::size_t>(channels) * sizeof(T));
            }
          }
        }
      }
    }
  }
}

template <typename T>
void col2im(const Mat<T>& cols, Index channels, Spatial in, Index kh, Index kw, Index stride, Index pad_h,
            Index pad_w, Spatial out, Mat<T>& dx) {
  const Index pixels_in = in.pixels(), pixels_out = out.pixels();
  const Index batch = cols.cols() / pixels_out;
  const Index rows = cols.rows();
  for (Index b = 0; b < batch; ++b) {
    for (Index oy = 0; oy < out.h; ++oy) {
      for (Index ox = 0; ox < out.w; ++ox) {
        const T* col = cols.data() + (b * pixels_out + oy * out.w + ox) * rows;
        for (Index ky = 0; ky < kh; ++ky) {
          const Index iy = oy * stride - pad_h + ky;
          if (iy < 0 || iy >= in.h) continue;
          for (Index kx = 0; kx < kw; ++kx) {
            const Index ix = ox * stride - pad_w + kx;
            if (ix < 0 || ix >= in.w) continue;
            dx.col(b * pixels_in + iy * in.w + ix) +=
                ConstMatMap<T>(col + (ky * kw + kx) * channels, channels, 1).col(0);
          }
        }
      }
    }
  }
}

namespace {

// The shared body of Conv2d and Conv1d (Conv1d is a 1 x k kernel over a 1 x L map).
template <typename T>
struct ConvCore {
  Index in_c, out_c, kh, kw, stride, pad_h, pad_w;
  bool pointwise() const { return kh == 1 && kw == 1 && stride == 1 && pad_h == 0 && pad_w == 0; }
  Spatial out_size(Spatial in) const {
    return {(in.h + 2 * pad_h - kh) / stride + 1, (in.w + 2 * pad_w - kw) / stride + 1};
  }
  void check_input(const Mat<T>& x, Spatial in, const std::string& where) const {
    require_shape(x, in_c, -1, where + " input channels");
    require(in.h > 0 && in.w > 0 && x.cols() % in.pixels() == 0, where,
            "input has " + std::to_string(x.cols()) + " columns, not a multiple of " + std::to_string(in.h) +
                "x" + std::to_string(in.w) + " pixels");
    require(in.h + 2 * pad_h >= kh && in.w + 2 * pad_w >= kw, where,
            "input " + std::to_string(in.h) + "x" + std::to_string(in.w) + " is smaller than the kernel");
  }
  Mat<T> forward(const Param<T>& w, const Param<T>& b, const Mat<T>& x, Spatial in) const {
    const Spatial out = out_size(in);
    const Index batch = x.cols() / in.pixels();
    Mat<T> y(out_c, out.pixels() * batch);
    if (pointwise()) {
      gemm<T>(w.value(), false, x, false, y);
    } else {
      Mat<T> cols;
      im2col(x, in_c, in, kh, kw, stride, pad_h, pad_w, out, cols);
      gemm<T>(w.value(), false, cols, false, y);
    }
    if (b.valid()) y.colwise() += b.value().col(0);
    return y;
  }
  Mat<T> backward(const Param<T>& w, const Param<T>& b, const Mat<T>& dy, const Mat<T>& x, Spatial in) const {
    const Spatial out = out_size(in);
    if (b.valid()) b.grad().col(0) += dy.rowwise().sum();
    Mat<T> dx(in_c, x.cols());
    if (pointwise()) {
      gemm<T>(dy, false, x, true, w.grad(), T(1), T(1));
      gemm<T>(w.value(), true, dy, false, dx);
      return dx;
    }
    Mat<T> cols;
    im2col(x, in_c, in, kh, kw, stride, pad_h, pad_w, out, cols);
    gemm<T>(dy, false, cols, true, w.grad(), T(1), T(1));
    gemm<T>(w.value(), true, dy, false, cols);  // cols now holds dcols
    dx.setZero();
    col2im(cols, in_c, in, kh, kw, stride, pad_h, pad_w, out, dx);
    return dx;
  }
};

}  // namespace

template <typename T>
Conv2d<T>::Conv2d(ParamStore<T>& store, const std::string& name, Index in_channels, Index out_channels,
                  Index kernel, Index stride, Index padding, bool bias)
    : name_(name), in_c_(in_channels), out_c_(out_channels), k_(kernel), stride_(stride), pad_(padding) {
  require(in_channels > 0 && out_channels > 0 && kernel > 0 && stride > 0 && padding >= 0,
          "Conv2d '" + name + "'", "channels, kernel and stride must be positive, padding non-negative");
  const Index fan_in = in_channels * kernel * kernel;
  w_ = store.add(name + ".weight", out_c_, fan_in, Init::fan_in_uniform(fan_in));
  if (bias) b_ = store.add(name + ".bias", out_c_, 1, Init::fan_in_uniform(fan_in));
}

template <typename T>
Spatial Conv2d<T>::output_size(Spatial in) const {
  return ConvCore<T>{in_c_, out_c_, k_, k_, stride_, pad_, pad_}.out_size(in);
}

template <typename T>
Mat<T> Conv2d<T>::forward(const Mat<T>& x, Spatial in, Cache* cache) const {
  const ConvCore<T> core{in_c_, out_c_, k_, k_, stride_, pad_, pad_};
  core.check_input(x, in, "Conv2d '" + name_ + "' forward");
  Mat<T> y = core.forward(w_, b_, x, in);
  if (cache) {
    cache->x = x;
    cache->in = in;
  }
  return y;
}

template <typename T>
Mat<T> Conv2d<T>::backward(const Mat<T>& dy, const Cache& cache) {
  const ConvCore<T> core{in_c_, out_c_, k_, k_, stride_, pad_, pad_};
  const Index batch = cache.x.cols() / std::max<Index>(1, cache.in.pixels());
  require_shape(dy, out_c_, core.out_size(cache.in).pixels() * batch, "Conv2d '" + name_ + "' backward dy");
  return core.backward(w_, b_, dy, cache.x, cache.in);
}

template <typename T>
Conv1d<T>::Conv1d(ParamStore<T>& store, const std::string& name, Index in_channels, Index out_channels,
                  Index kernel, Index padding, bool bias)
    : name_(name), in_c_(in_channels), out_c_(out_channels), k_(kernel), pad_(padding) {
  require(in_channels > 0 && out_channels > 0 && kernel > 0 && padding >= 0, "Conv1d '" + name + "'",
          "channels and kernel must be positive, padding non-negative");
  const Index fan_in = in_channels * kernel;
  w_ = store.add(name + ".weight", out_c_, fan_in, Init::fan_in_uniform(fan_in));
  if (bias) b_ = store.add(name + ".bias", out_c_, 1, Init::fan_in_uniform(fan_in));
}

template <typename T>
Mat<T> Conv1d<T>::forward(const Mat<T>& x, Index length, Cache* cache) const {
  const ConvCore<T> core{in_c_, out_c_, 1, k_, 1, 0, pad_};
  core.check_input(x, Spatial{1, length}, "Conv1d '" + name_ + "' forward");
  Mat<T> y = core.forward(w_, b_, x, Spatial{1, length});
  if (cache) {
    cache->x = x;
    cache->length = length;
  }
  return y;
}

template <typename T>
Mat<T> Conv1d<T>::backward(const Mat<T>& dy, const Cache& cache) {
  const ConvCore<T> core{in_c_, out_c_, 1, k_, 1, 0, pad_};
  const Index batch = cache.x.cols() / std::max<Index>(1, cache.length);
  require_shape(dy, out_c_, output_length(cache.length) * batch, "Conv1d '" + name_ + "' backward dy");
  return core.backward(w_, b_, dy, cache.x, Spatial{1, cache.length});
}

#define ABEN_NN_INSTANTIATE(T)                                                                       \
  template void im2col<T>(const Mat<T>&, Index, Spatial, Index, Index, Index, Index, Index, Spatial, \
                          Mat<T>&);                                                                  \
  template void col2im<T>(const Mat<T>&, Index, Spatial, Index, Index, Index, Index, Index, Spatial, \
                          Mat<T>&);                                                                  \
  template class Conv2d<T>;                                                                          \
  template class Conv1d<T>;
ABEN_NN_INSTANTIATE(float)
ABEN_NN_INSTANTIATE(double)
#undef ABEN_NN_INSTANTIATE

}  // namespace aben::nn
