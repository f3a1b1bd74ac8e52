#pragma once
// Convolutions on the (C, H*W*B) layout (see tensor.hpp): im2col + ONE GEMM per call.
//   Conv2d: square kernel k (3x3, 1x1, ...), zero padding, stride; x (C_in, H*W*B) ->
//           y (C_out, Ho*Wo*B), Ho = (H + 2p - k) / s + 1 (floor), likewise Wo.
//   Conv1d: kernel k, zero padding, stride 1, over (C_in, L*B) -> (C_out, Lo*B), Lo = L + 2p - k + 1.
// Weight layouts: Conv2d (C_out, k*k*C_in) with column (ky*k + kx)*C_in + c_in; Conv1d
// (C_out, k*C_in) with column kx*C_in + c_in. (A PyTorch weight (C_out, C_in, kh, kw) maps to
// column (ky*kw + kx)*C_in + c_in.) A 1x1 stride-1 convolution skips im2col: y = W x.
// Contract: forward(x, in, &cache) keeps x (not the im2col matrix, which is k*k times larger:
// backward rebuilds it); backward ACCUMULATES dW, db and returns dx.
#include <string>

#include "aben/nn/params.hpp"

namespace aben::nn {

// im2col for a kh x kw kernel: x (C, H*W*B) -> cols (kh*kw*C, Ho*Wo*B), row (ky*kw + kx)*C + c.
template <typename T>
void im2col(const Mat<T>& x, Index channels, Spatial in, Index kh, Index kw, Index stride, Index pad_h,
            Index pad_w, Spatial out, Mat<T>& cols);
// Adjoint of im2col: accumulates cols back into dx (C, H*W*B) (dx must be sized and zeroed).
template <typename T>
void col2im(const Mat<T>& cols, Index channels, Spatial in, Index kh, Index kw, Index stride, Index pad_h,
            Index pad_w, Spatial out, Mat<T>& dx);

template <typename T>
class Conv2d {
 public:
  struct Cache {
    Mat<T> x;    // (C_in, H*W*B)
    Spatial in;  // H, W of x
  };

  Conv2d(ParamStore<T>& store, const std::string& name, Index in_channels, Index out_channels, Index kernel,
         Index stride = 1, Index padding = 0, bool bias = true);

  Spatial output_size(Spatial in) const;
  Mat<T> forward(const Mat<T>& x, Spatial in, Cache* cache = nullptr) const;
  Mat<T> backward(const Mat<T>& dy, const Cache& cache);

  Index in_channels() const { return in_c_; }
  Index out_channels() const { return out_c_; }
  Index kernel() const { return k_; }
  Index stride() const { return stride_; }
  Index padding() const { return pad_; }
  const Param<T>& weight() const { return w_; }  // (C_out, k*k*C_in)
  const Param<T>& bias() const { return b_; }    // (C_out, 1)

 private:
  std::string name_;
  Index in_c_, out_c_, k_, stride_, pad_;
  Param<T> w_;  // (C_out, k*k*C_in)
  Param<T> b_;  // (C_out, 1)
};

template <typename T>
class Conv1d {
 public:
  struct Cache {
    Mat<T> x;  // (C_in, L*B)
    Index length = 0;
  };

  Conv1d(ParamStore<T>& store, const std::string& name, Index in_channels, Index out_channels, Index kernel,
         Index padding = 0, bool bias = true);

  Index output_length(Index length) const { return length + 2 * pad_ - k_ + 1; }
  Mat<T> forward(const Mat<T>& x, Index length, Cache* cache = nullptr) const;
  Mat<T> backward(const Mat<T>& dy, const Cache& cache);

  const Param<T>& weight() const { return w_; }  // (C_out, k*C_in)
  const Param<T>& bias() const { return b_; }    // (C_out, 1)

 private:
  std::string name_;
  Index in_c_, out_c_, k_, pad_;
  Param<T> w_;  // (C_out, k*C_in)
  Param<T> b_;  // (C_out, 1)
};

}  // namespace aben::nn
