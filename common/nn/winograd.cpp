#include "aben/nn/winograd.hpp"

#include <Eigen/LU>
#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "aben/nn/gemm.hpp"

namespace aben::nn {
namespace {

constexpr Index kKernel = 3;

// Evaluation of a polynomial with k coefficients at the n - 1 finite points and at infinity
// (its leading coefficient): (n, k).
Mat<double> evaluation(const std::vector<double>& points, Index k) {
  const Index n = static_cast<Index>(points.size()) + 1;
  Mat<double> e = Mat<double>::Zero(n, k);
  for (Index r = 0; r + 1 < n; ++r) {
    double power = 1.0;
    for (Index j = 0; j < k; ++j, power *= points[static_cast<std::size_t>(r)]) e(r, j) = power;
  }
  e(n - 1, k - 1) = 1.0;
  return e;
}

ConvAlgorithm algorithm_from_environment() {
  const char* env = std::getenv("ABEN_CONV");
  if (env == nullptr || std::string(env).empty() || std::string(env) == "auto") return ConvAlgorithm::kAuto;
  if (std::string(env) == "im2col") return ConvAlgorithm::kIm2col;
  if (std::string(env) == "winograd") return ConvAlgorithm::kWinograd;
  throw std::invalid_argument("ABEN_CONV='" + std::string(env) + "': expected auto, im2col or winograd");
}

std::atomic<ConvAlgorithm>& algorithm_setting() {
  static std::atomic<ConvAlgorithm> setting{algorithm_from_environment()};
  return setting;
}

}  // namespace

void set_conv_algorithm(ConvAlgorithm algorithm) { algorithm_setting().store(algorithm); }
ConvAlgorithm conv_algorithm() { return algorithm_setting().load(); }

// Toom-Cook: the linear convolution c = a * g (a of length m) is c = E_n^-1 [(E_m a) .* (E_3 g)].
// Its transpose in a is the correlation y_i = sum_k g_k d_{i+k} that a convolution layer
// computes: y = E_m^T [(E_3 g) .* (E_n^-T d)], so A^T = E_m^T, G = E_3, B^T = E_n^-T.
WinogradTransform::WinogradTransform(Index tile) : m(tile), n(tile + kKernel - 1) {
  require(tile >= 2 && tile <= 4, "WinogradTransform", "tile must be 2, 3 or 4, not " + std::to_string(tile));
  static const std::array<double, 5> all_points{0.0, 1.0, -1.0, 2.0, -2.0};
  const std::vector<double> points(all_points.begin(), all_points.begin() + (n - 1));
  at = evaluation(points, m).transpose();
  g = evaluation(points, kKernel);
  bt = evaluation(points, n).inverse().transpose();
  // Exact zeros stay zero, so the transforms can skip them.
  bt = bt.unaryExpr([](double x) { return std::abs(x) < 1e-12 ? 0.0 : x; });
}

template <typename T>
Index Winograd3x3<T>::best_tile(Spatial map) {
  Index best = 2, best_cost = std::numeric_limits<Index>::max();
  for (Index m = 2; m <= 4; ++m) {
    const Index tiles = ((map.h + m - 1) / m) * ((map.w + m - 1) / m);
    const Index cost = tiles * (m + 2) * (m + 2);
    if (cost < best_cost) best = m, best_cost = cost;
  }
  return best;
}

template <typename T>
bool Winograd3x3<T>::applies_to(const Conv2d<T>& conv) {
  return conv.kernel() == kKernel && conv.stride() == 1 && conv.padding() == 1;
}

template <typename T>
bool Winograd3x3<T>::worth_it(const Conv2d<T>& conv, Spatial map, Index batch) {
  const Index m = best_tile(map);
  const Index tiles = ((map.h + m - 1) / m) * ((map.w + m - 1) / m) * batch;
  return applies_to(conv) && conv.in_channels() >= 128 && conv.out_channels() >= 128 && tiles >= 64;
}

template <typename T>
bool Winograd3x3<T>::chosen_for(const Conv2d<T>& conv, Spatial map, Index batch) {
  switch (conv_algorithm()) {
    case ConvAlgorithm::kIm2col:
      return false;
    case ConvAlgorithm::kWinograd:
      return applies_to(conv);
    case ConvAlgorithm::kAuto:
      break;
  }
  return worth_it(conv, map, batch);
}

template <typename T>
Winograd3x3<T>::Winograd3x3(const Conv2d<T>& conv, Spatial map, Index tile)
    : conv_(&conv), tf_(tile == 0 ? best_tile(map) : tile), map_(map) {
  require(applies_to(conv), "Winograd3x3", "needs a 3x3 convolution with stride 1 and padding 1");
  require(map.h > 0 && map.w > 0, "Winograd3x3", "empty map");
  at_ = tf_.at.cast<T>();
  g_ = tf_.g.cast<T>();
  bt_ = tf_.bt.cast<T>();
  th_ = (map.h + tf_.m - 1) / tf_.m;
  tw_ = (map.w + tf_.m - 1) / tf_.m;
  const Index n = tf_.n, cin = conv.in_channels(), cout = conv.out_channels();
  const auto w = conv.weight().value();  // (C_out, 9 * C_in), column (ky * 3 + kx) * C_in + c
  // U[u][v] = sum_ky sum_kx G(u, ky) G(v, kx) W[ky][kx], one separable pass per side.
  Mat<T> half = Mat<T>::Zero(cout, n * kKernel * cin);  // block u * 3 + kx
  for (Index u = 0; u < n; ++u)
    for (Index kx = 0; kx < kKernel; ++kx)
      for (Index ky = 0; ky < kKernel; ++ky)
        if (g_(u, ky) != T(0))
          half.middleCols((u * kKernel + kx) * cin, cin) +=
              g_(u, ky) * w.middleCols((ky * kKernel + kx) * cin, cin);
  u_ = Mat<T>::Zero(cout, n * n * cin);
  for (Index u = 0; u < n; ++u)
    for (Index v = 0; v < n; ++v)
      for (Index kx = 0; kx < kKernel; ++kx)
        if (g_(v, kx) != T(0))
          u_.middleCols((u * n + v) * cin, cin) += g_(v, kx) * half.middleCols((u * kKernel + kx) * cin, cin);
}

template <typename T>
void Winograd3x3<T>::check_columns(const Mat<T>& m, Index rows, const char* what) const {
  require(m.rows() == rows && m.cols() % map_.pixels() == 0, std::string("Winograd3x3 ") + what,
          "expected (" + std::to_string(rows) + ", k * " + std::to_string(map_.pixels()) + "), got (" +
              std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + ")");
}

template <typename T>
void Winograd3x3<T>::transform_input(const Mat<T>& x, Mat<T>& v) const {
  const Index n = tf_.n, m = tf_.m, c = x.rows(), pixels = map_.pixels();
  const Index batch = x.cols() / pixels, tiles = tiles_per_image() * batch;
  v.resize(c, n * n * tiles);
  Mat<T> d(c, n * n), half(c, n * n);  // one tile: d column i * n + j, half column u * n + j
  for (Index b = 0; b < batch; ++b)
    for (Index ty = 0; ty < th_; ++ty)
      for (Index tx = 0; tx < tw_; ++tx) {
        const Index t = (b * th_ + ty) * tw_ + tx;
        for (Index i = 0; i < n; ++i)
          for (Index j = 0; j < n; ++j) {
            const Index iy = ty * m - 1 + i, ix = tx * m - 1 + j;
            if (iy < 0 || iy >= map_.h || ix < 0 || ix >= map_.w)
              d.col(i * n + j).setZero();
            else
              d.col(i * n + j) = x.col(b * pixels + iy * map_.w + ix);
          }
        half.setZero();
        for (Index u = 0; u < n; ++u)
          for (Index i = 0; i < n; ++i)
            if (const T k = bt_(u, i); k != T(0))
              for (Index j = 0; j < n; ++j) half.col(u * n + j) += k * d.col(i * n + j);
        for (Index u = 0; u < n; ++u)
          for (Index vv = 0; vv < n; ++vv) {
            auto out = v.col((u * n + vv) * tiles + t);
            out.setZero();
            for (Index j = 0; j < n; ++j)
              if (const T k = bt_(vv, j); k != T(0)) out += k * half.col(u * n + j);
          }
      }
}

template <typename T>
Mat<T> Winograd3x3<T>::forward(const Mat<T>& x) const {
  const Index n = tf_.n, m = tf_.m, cin = conv_->in_channels(), cout = conv_->out_channels();
  check_columns(x, cin, "forward input");
  const Index pixels = map_.pixels(), batch = x.cols() / pixels, tiles = tiles_per_image() * batch;
  Mat<T> v;
  transform_input(x, v);
  Mat<T> prod(cout, n * n * tiles);  // block xi = M_xi
  for (Index xi = 0; xi < n * n; ++xi)
    gemm<T>(u_.middleCols(xi * cin, cin), false, v.middleCols(xi * tiles, tiles), false,
            prod.middleCols(xi * tiles, tiles));
  Mat<T> y(cout, x.cols());
  Mat<T> half(cout, m * n);  // column p * n + v
  for (Index b = 0; b < batch; ++b)
    for (Index ty = 0; ty < th_; ++ty)
      for (Index tx = 0; tx < tw_; ++tx) {
        const Index t = (b * th_ + ty) * tw_ + tx;
        half.setZero();
        for (Index p = 0; p < m; ++p)
          for (Index u = 0; u < n; ++u)
            if (const T k = at_(p, u); k != T(0))
              for (Index vv = 0; vv < n; ++vv) half.col(p * n + vv) += k * prod.col((u * n + vv) * tiles + t);
        for (Index p = 0; p < m; ++p)
          for (Index q = 0; q < m; ++q) {
            const Index oy = ty * m + p, ox = tx * m + q;
            if (oy >= map_.h || ox >= map_.w) continue;
            auto out = y.col(b * pixels + oy * map_.w + ox);
            out.setZero();
            for (Index vv = 0; vv < n; ++vv)
              if (const T k = at_(q, vv); k != T(0)) out += k * half.col(p * n + vv);
          }
      }
  if (conv_->bias().valid()) y.colwise() += conv_->bias().value().col(0);
  return y;
}

template <typename T>
Mat<T> Winograd3x3<T>::backward(const Mat<T>& dy, const Mat<T>& x) {
  const Index n = tf_.n, m = tf_.m, cin = conv_->in_channels(), cout = conv_->out_channels();
  check_columns(dy, cout, "backward dy");
  check_columns(x, cin, "backward input");
  require(dy.cols() == x.cols(), "Winograd3x3 backward", "dy and x have different batch sizes");
  const Index pixels = map_.pixels(), batch = x.cols() / pixels, tiles = tiles_per_image() * batch;
  if (conv_->bias().valid()) conv_->bias().grad().col(0) += dy.rowwise().sum();
  // dM = the adjoint of the output transform: dM[u][v] = sum_p sum_q A^T(p, u) A^T(q, v) dY[p][q].
  Mat<T> dprod(cout, n * n * tiles);
  Mat<T> half(cout, n * m);  // column u * m + q
  for (Index b = 0; b < batch; ++b)
    for (Index ty = 0; ty < th_; ++ty)
      for (Index tx = 0; tx < tw_; ++tx) {
        const Index t = (b * th_ + ty) * tw_ + tx;
        half.setZero();
        for (Index p = 0; p < m; ++p) {
          const Index oy = ty * m + p;
          if (oy >= map_.h) continue;
          for (Index q = 0; q < m; ++q) {
            const Index ox = tx * m + q;
            if (ox >= map_.w) continue;
            const auto g = dy.col(b * pixels + oy * map_.w + ox);
            for (Index u = 0; u < n; ++u)
              if (const T k = at_(p, u); k != T(0)) half.col(u * m + q) += k * g;
          }
        }
        for (Index u = 0; u < n; ++u)
          for (Index vv = 0; vv < n; ++vv) {
            auto out = dprod.col((u * n + vv) * tiles + t);
            out.setZero();
            for (Index q = 0; q < m; ++q)
              if (const T k = at_(q, vv); k != T(0)) out += k * half.col(u * m + q);
          }
      }
  Mat<T> v;
  transform_input(x, v);
  if (!du_dirty_) du_ = Mat<T>::Zero(cout, n * n * cin);
  du_dirty_ = true;
  Mat<T> dv(cin, n * n * tiles);
  for (Index xi = 0; xi < n * n; ++xi) {
    gemm<T>(dprod.middleCols(xi * tiles, tiles), false, v.middleCols(xi * tiles, tiles), true,
            du_.middleCols(xi * cin, cin), T(1), T(1));
    gemm<T>(u_.middleCols(xi * cin, cin), true, dprod.middleCols(xi * tiles, tiles), false,
            dv.middleCols(xi * tiles, tiles));
  }
  // dx = the adjoint of the input transform, tiles overlapping by 2 rows and columns add up.
  Mat<T> dx = Mat<T>::Zero(cin, x.cols());
  Mat<T> dhalf(cin, n * n);  // column i * n + v
  for (Index b = 0; b < batch; ++b)
    for (Index ty = 0; ty < th_; ++ty)
      for (Index tx = 0; tx < tw_; ++tx) {
        const Index t = (b * th_ + ty) * tw_ + tx;
        dhalf.setZero();
        for (Index u = 0; u < n; ++u)
          for (Index i = 0; i < n; ++i)
            if (const T k = bt_(u, i); k != T(0))
              for (Index vv = 0; vv < n; ++vv) dhalf.col(i * n + vv) += k * dv.col((u * n + vv) * tiles + t);
        for (Index i = 0; i < n; ++i) {
          const Index iy = ty * m - 1 + i;
          if (iy < 0 || iy >= map_.h) continue;
          for (Index j = 0; j < n; ++j) {
            const Index ix = tx * m - 1 + j;
            if (ix < 0 || ix >= map_.w) continue;
            auto out = dx.col(b * pixels + iy * map_.w + ix);
            for (Index vv = 0; vv < n; ++vv)
              if (const T k = bt_(vv, j); k != T(0)) out += k * dhalf.col(i * n + vv);
          }
        }
      }
  return dx;
}

template <typename T>
void Winograd3x3<T>::flush_weight_grad() {
  if (!du_dirty_) return;
  const Index n = tf_.n, cin = conv_->in_channels(), cout = conv_->out_channels();
  // dW[ky][kx] += sum_u sum_v G(u, ky) G(v, kx) dU[u][v], the transpose of the constructor's map.
  Mat<T> half = Mat<T>::Zero(cout, kKernel * n * cin);  // block ky * n + v
  for (Index ky = 0; ky < kKernel; ++ky)
    for (Index v = 0; v < n; ++v)
      for (Index u = 0; u < n; ++u)
        if (g_(u, ky) != T(0))
          half.middleCols((ky * n + v) * cin, cin) += g_(u, ky) * du_.middleCols((u * n + v) * cin, cin);
  auto dw = conv_->weight().grad();
  for (Index ky = 0; ky < kKernel; ++ky)
    for (Index kx = 0; kx < kKernel; ++kx)
      for (Index v = 0; v < n; ++v)
        if (g_(v, kx) != T(0))
          dw.middleCols((ky * kKernel + kx) * cin, cin) +=
              g_(v, kx) * half.middleCols((ky * n + v) * cin, cin);
  du_dirty_ = false;
}

template class Winograd3x3<float>;
template class Winograd3x3<double>;

}  // namespace aben::nn
