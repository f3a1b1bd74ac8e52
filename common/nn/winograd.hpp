#pragma once
// Winograd minimal filtering F(m x m, 3 x 3) (Lavin and Gray 2016, "Fast algorithms for
// convolutional neural networks") for a Conv2d with a 3x3 kernel, stride 1 and padding 1, on the
// (C, H*W*B) layout of tensor.hpp.
//
// Each m x m output tile comes from an n x n input tile (n = m + 2) as
//   Y = A^T [ U (.) V ] A,   U = G g G^T (the weights),   V = B^T d B (the input tile),
// so a convolution becomes n^2 independent products  M_xi (C_out, T) = U_xi (C_out, C_in) V_xi
// (C_in, T) over the T = tiles * B tiles, with (n / m)^2 / 9 of the multiplications of im2col:
// 25 / 81 for F(3,3) on a 3x3 map, 144 / 441 for F(4,3) on a 7x7 map.
//
// Why a prepared object and not a Conv2d mode: the model runs the same convolution at every
// decoding step of a training pass. The weights are transformed once per pass (constructor), the
// weight gradient is accumulated in the transformed domain across the steps and mapped back once
// (flush_weight_grad), so the per-step cost is the products and the cheap tile transforms.
// Backward is the exact adjoint of this forward (not of the ideal convolution), so gradient checks
// hold to rounding.
#include "aben/nn/conv.hpp"

namespace aben::nn {

// Which algorithm the layers that can choose use for their 3x3 convolutions (the model's VAB in a
// training pass): kAuto takes Winograd where Winograd3x3::worth_it says so. Process-wide;
// ABEN_CONV=auto|im2col|winograd sets the default (benchmarks compare both, tests force one).
enum class ConvAlgorithm { kAuto, kIm2col, kWinograd };
void set_conv_algorithm(ConvAlgorithm algorithm);
ConvAlgorithm conv_algorithm();

// The transform matrices of F(m, 3) from the interpolation points 0, 1, -1, 2, -2 (as many as
// needed) and infinity, in double: A^T (m, n), G (n, 3), B^T (n, n), n = m + 2.
struct WinogradTransform {
  Index m = 0, n = 0;
  Mat<double> at, g, bt;
  explicit WinogradTransform(Index tile);
};

template <typename T>
class Winograd3x3 {
 public:
  // The output tile (2, 3 or 4) with the fewest products per image: 3 on a 3x3 map, 4 on 7x7.
  static Index best_tile(Spatial map);
  // True when the products are large enough for the transforms to pay: at least 128 input and
  // output channels and 64 tiles over the batch, the columns of each of the (m+2)^2 products
  // (model_bench, docs/performance.md). Below that each product streams its C_out x C_in weights
  // for too few columns: the paper's pooled 3x3 map at batch 32 (one tile an image) was slower on
  // AVX2 and no faster on AVX-512, its unpooled 7x7 map (four) 1.33x faster. Decoding one sample
  // streams 25 / 9 to 4x the weight bytes of im2col and stays there too.
  static bool worth_it(const Conv2d<T>& conv, Spatial map, Index batch);
  static bool applies_to(const Conv2d<T>& conv);  // 3x3, stride 1, padding 1
  // conv_algorithm()'s verdict for this convolution: kIm2col never, kWinograd wherever it
  // applies, kAuto where it is worth it.
  static bool chosen_for(const Conv2d<T>& conv, Spatial map, Index batch);

  // Transforms conv's current weights for maps of `map` (tile: best_tile(map) when 0).
  Winograd3x3(const Conv2d<T>& conv, Spatial map, Index tile = 0);

  // x (C_in, H*W*B) -> y (C_out, H*W*B), bias added. Keep x for backward, as Conv2d's cache does.
  Mat<T> forward(const Mat<T>& x) const;
  // dy (C_out, H*W*B) and the forward's x -> dx; accumulates the bias gradient into the conv's
  // and the weight gradient into this object's transformed-domain buffer.
  Mat<T> backward(const Mat<T>& dy, const Mat<T>& x);
  // Adds the accumulated weight gradient (G^T dU G per tap) to the conv's weight gradient and
  // clears the buffer. Call once after the last backward of a pass.
  void flush_weight_grad();

  Index tile() const { return tf_.m; }

 private:
  Index tiles_per_image() const { return th_ * tw_; }
  void check_columns(const Mat<T>& m, Index rows, const char* what) const;
  // x -> V (C_in, n^2 * T): block xi = (u * n + v) holds the transformed tiles' channel vectors.
  void transform_input(const Mat<T>& x, Mat<T>& v) const;

  const Conv2d<T>* conv_;
  WinogradTransform tf_;
  Mat<T> at_, g_, bt_;  // tf_'s matrices in T
  Spatial map_;
  Index th_ = 0, tw_ = 0;  // tiles down and across
  Mat<T> u_;               // (C_out, n^2 * C_in): block xi = U_xi
  Mat<T> du_;              // (C_out, n^2 * C_in): the weight gradient in the transformed domain
  bool du_dirty_ = false;
};

}  // namespace aben::nn
