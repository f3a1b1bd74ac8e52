#include "aben/nn/bf16.hpp"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace aben::nn {
namespace {

constexpr Index kTile = Bf16Matrix::kTileRows;

thread_local const Bf16Weights* t_active = nullptr;

// Writes one tile's sums: C(r0 + i, j) = alpha * acc[i] + beta * C(r0 + i, j) for the tile's rows.
void store_column(const float* acc, MatRef<float>& c, Index r0, Index rows, Index j, float alpha,
                  float beta) {
  float* out = c.data() + j * c.outerStride() + r0;
  for (Index i = 0; i < rows; ++i) out[i] = beta == 0.0f ? alpha * acc[i] : alpha * acc[i] + beta * out[i];
}

// The portable kernel: each entry summed over k in order with fused multiply-adds, as the AVX2
// one sums it, so both give the same bits.
void tiles_portable(const Bf16Matrix& a, const ConstMatRef<float>& b, MatRef<float>& c, float alpha,
                    float beta, Index t0, Index t1) {
  const Index k = a.cols(), n = b.cols();
  float acc[kTile];
  for (Index t = t0; t < t1; ++t) {
    const std::uint16_t* p = a.tile(t);
    const Index r0 = t * kTile, rows = std::min(kTile, a.rows() - r0);
    for (Index j = 0; j < n; ++j) {
      std::fill(acc, acc + kTile, 0.0f);
      const float* bj = b.data() + j * b.outerStride();
      for (Index kk = 0; kk < k; ++kk)
        for (Index i = 0; i < kTile; ++i) acc[i] = std::fma(from_bf16(p[kk * kTile + i]), bj[kk], acc[i]);
      store_column(acc, c, r0, rows, j, alpha, beta);
    }
  }
}

// NC columns of B at a time against one tile (4 vectors of 8 rows): 4 * NC accumulators.
template <int NC>
__attribute__((target("avx2,fma"))) void tile_columns_avx2(const std::uint16_t* p, Index k,
                                                           const float* const* bj, float (*acc)[kTile]) {
  __m256 sum[NC][4];
  for (int c = 0; c < NC; ++c)
    for (int v = 0; v < 4; ++v) sum[c][v] = _mm256_setzero_ps();
  for (Index kk = 0; kk < k; ++kk) {
    const std::uint16_t* col = p + kk * kTile;
    __m256 w[4];
    for (int v = 0; v < 4; ++v) {
      const __m128i half = _mm_loadu_si128(reinterpret_cast<const __m128i*>(col + 8 * v));
      w[v] = _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_cvtepu16_epi32(half), 16));
    }
    for (int c = 0; c < NC; ++c) {
      const __m256 x = _mm256_broadcast_ss(bj[c] + kk);
      for (int v = 0; v < 4; ++v) sum[c][v] = _mm256_fmadd_ps(w[v], x, sum[c][v]);
    }
  }
  for (int c = 0; c < NC; ++c)
    for (int v = 0; v < 4; ++v) _mm256_storeu_ps(acc[c] + 8 * v, sum[c][v]);
}

__attribute__((target("avx2,fma"))) void tiles_avx2(const Bf16Matrix& a, const ConstMatRef<float>& b,
                                                    MatRef<float>& c, float alpha, float beta, Index t0,
                                                    Index t1) {
  const Index k = a.cols(), n = b.cols();
  alignas(32) float acc[3][kTile];
  for (Index t = t0; t < t1; ++t) {
    const std::uint16_t* p = a.tile(t);
    const Index r0 = t * kTile, rows = std::min(kTile, a.rows() - r0);
    for (Index j0 = 0; j0 < n; j0 += 3) {
      const int nc = static_cast<int>(std::min<Index>(3, n - j0));
      const float* bj[3];
      for (int q = 0; q < nc; ++q) bj[q] = b.data() + (j0 + q) * b.outerStride();
      if (nc == 3)
        tile_columns_avx2<3>(p, k, bj, acc);
      else if (nc == 2)
        tile_columns_avx2<2>(p, k, bj, acc);
      else
        tile_columns_avx2<1>(p, k, bj, acc);
      for (int q = 0; q < nc; ++q) store_column(acc[q], c, r0, rows, j0 + q, alpha, beta);
    }
  }
}

std::atomic<bool> g_force_portable{false};

bool use_avx2() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has && !g_force_portable.load(std::memory_order_relaxed);
}

}  // namespace

std::uint16_t to_bf16(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  if (std::isnan(x)) return static_cast<std::uint16_t>((u >> 16) | 0x40);  // stays a NaN
  u += 0x7FFFu + ((u >> 16) & 1u);
  return static_cast<std::uint16_t>(u >> 16);
}

float from_bf16(std::uint16_t x) {
  const std::uint32_t u = static_cast<std::uint32_t>(x) << 16;
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

Bf16Matrix::Bf16Matrix(const ConstMatRef<float>& a)
    : rows_(a.rows()), cols_(a.cols()), data_(static_cast<std::size_t>(tiles() * cols_ * kTileRows), 0) {
  for (Index t = 0; t < tiles(); ++t) {
    std::uint16_t* p = data_.data() + t * cols_ * kTileRows;
    const Index r0 = t * kTileRows, rows = std::min(kTileRows, rows_ - r0);
    for (Index j = 0; j < cols_; ++j)
      for (Index i = 0; i < rows; ++i) p[j * kTileRows + i] = to_bf16(a(r0 + i, j));
  }
}

float Bf16Matrix::at(Index r, Index c) const {
  return from_bf16(tile(r / kTileRows)[c * kTileRows + r % kTileRows]);
}

void bf16_gemm_tiles(const Bf16Matrix& a, const ConstMatRef<float>& b, MatRef<float>& c, float alpha,
                     float beta, Index t0, Index t1) {
  if (b.rows() != a.cols() || c.rows() != a.rows() || c.cols() != b.cols() || b.cols() > kBf16MaxColumns)
    throw std::invalid_argument("bf16_gemm: A is (" + std::to_string(a.rows()) + ", " +
                                std::to_string(a.cols()) + "), B " + shape_of(b) + ", C " + shape_of(c) +
                                " (at most " + std::to_string(kBf16MaxColumns) + " columns)");
  if (use_avx2())
    tiles_avx2(a, b, c, alpha, beta, t0, t1);
  else
    tiles_portable(a, b, c, alpha, beta, t0, t1);
}

const char* bf16_kernel_name() { return use_avx2() ? "avx2" : "portable"; }
void force_portable_bf16_kernel(bool portable) { g_force_portable.store(portable); }

void Bf16Weights::add(const ConstMatRef<float>& a) { packed_.insert_or_assign(key_of(a), Bf16Matrix(a)); }

const Bf16Matrix* Bf16Weights::find(const ConstMatRef<float>& a) const {
  const auto it = packed_.find(key_of(a));
  return it == packed_.end() ? nullptr : &it->second;
}

std::size_t Bf16Weights::bytes() const {
  std::size_t n = 0;
  for (const auto& [key, m] : packed_)
    n += static_cast<std::size_t>(m.tiles() * m.cols() * Bf16Matrix::kTileRows) * sizeof(std::uint16_t);
  return n;
}

ScopedBf16Weights::ScopedBf16Weights(const Bf16Weights* weights) : previous_(t_active) { t_active = weights; }
ScopedBf16Weights::~ScopedBf16Weights() { t_active = previous_; }
const Bf16Weights* active_bf16_weights() { return t_active; }

}  // namespace aben::nn
