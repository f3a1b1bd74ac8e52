#pragma once
// bfloat16 copies of weight matrices for decoding (issue #17): greedy and beam decoding of a few
// samples are matrix-vector products, bound by the bytes of weights streamed per step, and bf16
// halves them. Activations and sums stay fp32; only the stored weights are rounded (to the
// nearest bf16, ties to even: 8 bits of mantissa, a relative error below 2^-9 per weight).
//
// Use: fill a Bf16Weights with the matrices a decoder multiplies, then, while a ScopedBf16Weights
// of it is alive on a thread, nn::gemm<float> on that thread takes the bf16 copy of every
// registered A it multiplies untransposed with at most kBf16MaxColumns columns. A matrix is
// registered by its address, shape and stride, so a copy goes stale when the weights change:
// refill the registry after training (Aben::set_decode_precision does).
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "aben/nn/tensor.hpp"

namespace aben::nn {

inline constexpr Index kBf16MaxColumns = 16;

// A (rows, cols) matrix in bf16, packed in tiles of kTileRows rows: tile t holds, column after
// column, rows t*kTileRows .. t*kTileRows + kTileRows - 1 (zero past the last row), so a product
// streams it front to back.
class Bf16Matrix {
 public:
  static constexpr Index kTileRows = 32;
  explicit Bf16Matrix(const ConstMatRef<float>& a);
  Index rows() const { return rows_; }
  Index cols() const { return cols_; }
  Index tiles() const { return (rows_ + kTileRows - 1) / kTileRows; }
  const std::uint16_t* tile(Index t) const { return data_.data() + t * cols_ * kTileRows; }
  float at(Index r, Index c) const;  // the stored value, as fp32

 private:
  Index rows_, cols_;
  std::vector<std::uint16_t> data_;
};

std::uint16_t to_bf16(float x);  // round to nearest, ties to even
float from_bf16(std::uint16_t x);

// C(:, rows of tiles [t0, t1)) = alpha * A * B + beta * C, B (A.cols(), n) with n <= kBf16MaxColumns;
// beta == 0 ignores C's old values. AVX2 + FMA kernels where the CPU has them (chosen at run
// time), portable code otherwise; both sum each entry in the same order.
void bf16_gemm_tiles(const Bf16Matrix& a, const ConstMatRef<float>& b, MatRef<float>& c, float alpha,
                     float beta, Index t0, Index t1);
// The kernel bf16_gemm_tiles runs: "avx2" where the CPU has AVX2 and FMA, else "portable". Tests
// force the portable one to compare it with the other (process-wide).
const char* bf16_kernel_name();
void force_portable_bf16_kernel(bool portable);

class Bf16Weights {
 public:
  void add(const ConstMatRef<float>& a);  // packs a copy; adding the same matrix again replaces it
  const Bf16Matrix* find(const ConstMatRef<float>& a) const;
  void clear() { packed_.clear(); }
  bool empty() const { return packed_.empty(); }
  std::size_t size() const { return packed_.size(); }
  std::size_t bytes() const;  // of the packed copies

 private:
  using Key = std::tuple<const float*, Index, Index, Index>;  // data, rows, cols, outer stride
  static Key key_of(const ConstMatRef<float>& a) { return {a.data(), a.rows(), a.cols(), a.outerStride()}; }
  std::map<Key, Bf16Matrix> packed_;
};

// The registry nn::gemm<float> consults on this thread (none outside a scope). Scopes nest.
class ScopedBf16Weights {
 public:
  explicit ScopedBf16Weights(const Bf16Weights* weights);
  ~ScopedBf16Weights();
  ScopedBf16Weights(const ScopedBf16Weights&) = delete;
  ScopedBf16Weights& operator=(const ScopedBf16Weights&) = delete;

 private:
  const Bf16Weights* previous_;
};
const Bf16Weights* active_bf16_weights();

}  // namespace aben::nn
