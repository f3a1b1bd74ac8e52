// bf16 weights for decoding: the rounding, the packed tiles, the product against a double-precision
// reference of the rounded weights, and which nn::gemm calls take the bf16 copy.
#include "aben/nn/bf16.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "aben/nn/gemm.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

Mat<float> random_float(Index rows, Index cols, std::uint64_t seed) {
  Rng rng(seed);
  return testing::random_mat(rows, cols, rng).cast<float>();
}

TEST(Bf16, RoundsToTheNearestWithTiesToEven) {
  EXPECT_EQ(to_bf16(1.0f), 0x3F80);
  EXPECT_EQ(to_bf16(-2.0f), 0xC000);
  EXPECT_EQ(from_bf16(0x3F80), 1.0f);
  // 1 + 2^-8 lies halfway between 1 and 1 + 2^-7: ties go to the even mantissa (1).
  EXPECT_EQ(to_bf16(1.0f + std::ldexp(1.0f, -8)), 0x3F80);
  // 1 + 3 * 2^-8 lies halfway between 1 + 2^-7 (odd) and 1 + 2^-6 (even).
  EXPECT_EQ(to_bf16(1.0f + 3 * std::ldexp(1.0f, -8)), 0x3F82);
  EXPECT_EQ(to_bf16(1.0f + std::ldexp(1.0f, -8) + std::ldexp(1.0f, -20)), 0x3F81);  // above halfway
  EXPECT_TRUE(std::isnan(from_bf16(to_bf16(std::numeric_limits<float>::quiet_NaN()))));
  EXPECT_TRUE(std::isinf(from_bf16(to_bf16(std::numeric_limits<float>::infinity()))));
  for (float x : {0.1f, -3.7f, 1e-20f, 12345.678f})
    EXPECT_LE(std::abs(from_bf16(to_bf16(x)) - x), std::abs(x) * std::ldexp(1.0f, -9)) << x;
}

TEST(Bf16, PacksEveryEntryIntoTilesOfRows) {
  const Mat<float> a = random_float(70, 5, 1);  // 3 tiles, the last one of 6 rows
  const Bf16Matrix p(a);
  EXPECT_EQ(p.tiles(), 3);
  for (Index r = 0; r < a.rows(); ++r)
    for (Index c = 0; c < a.cols(); ++c) ASSERT_EQ(p.at(r, c), from_bf16(to_bf16(a(r, c))));
}

TEST(Bf16, ProductMatchesTheRoundedWeightsInDouble) {
  for (auto [m, k, n] :
       {std::tuple<Index, Index, Index>{1, 1, 1}, {37, 19, 1}, {64, 300, 3}, {100, 64, 16}, {777, 513, 5}}) {
    SCOPED_TRACE(std::to_string(m) + "x" + std::to_string(k) + " x " + std::to_string(n));
    const Mat<float> a = random_float(m, k, 2), b = random_float(k, n, 3), c0 = random_float(m, n, 4);
    const Bf16Matrix p(a);
    Mat<double> rounded(m, k);
    for (Index r = 0; r < m; ++r)
      for (Index c = 0; c < k; ++c) rounded(r, c) = p.at(r, c);
    const Mat<double> expected = 0.5 * rounded * b.cast<double>() + 2.0 * c0.cast<double>();
    Mat<float> c = c0;
    MatRef<float> cr(c);
    bf16_gemm_tiles(p, b, cr, 0.5f, 2.0f, 0, p.tiles());
    EXPECT_LT((c.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5 * std::sqrt(static_cast<double>(k)));
    // beta = 0 ignores C's old values, even NaN
    c.setConstant(std::numeric_limits<float>::quiet_NaN());
    MatRef<float> cn(c);
    bf16_gemm_tiles(p, b, cn, 1.0f, 0.0f, 0, p.tiles());
    EXPECT_TRUE(c.allFinite());
  }
  // The portable kernel sums in the same order: the same bits as the AVX2 one.
  const Mat<float> a17 = random_float(131, 77, 11), b5 = random_float(77, 5, 12);
  const Bf16Matrix p17(a17);
  Mat<float> fast(131, 5), portable(131, 5);
  MatRef<float> fr(fast), pr(portable);
  bf16_gemm_tiles(p17, b5, fr, 1.0f, 0.0f, 0, p17.tiles());
  force_portable_bf16_kernel(true);
  EXPECT_STREQ(bf16_kernel_name(), "portable");
  bf16_gemm_tiles(p17, b5, pr, 1.0f, 0.0f, 0, p17.tiles());
  force_portable_bf16_kernel(false);
  EXPECT_EQ(fast, portable);

  const Mat<float> a = random_float(8, 4, 5), b = random_float(4, 17, 6);
  Mat<float> c(8, 17);
  MatRef<float> cr(c);
  EXPECT_THROW(bf16_gemm_tiles(Bf16Matrix(a), b, cr, 1.0f, 0.0f, 0, 1), std::invalid_argument);
}

TEST(Bf16, GemmTakesTheCopyOnlyOfRegisteredWeightsInScope) {
  // 600 x 400 x 2: big enough to be split over both cores
  const Mat<float> w = random_float(600, 400, 7), x = random_float(400, 2, 8),
                   wide = random_float(400, 20, 9);
  const Mat<float> fp32 = matmul<float>(w, false, x, false);
  Bf16Weights weights;
  weights.add(w);
  EXPECT_EQ(weights.size(), 1u);
  EXPECT_EQ(weights.bytes(), static_cast<std::size_t>(608 * 400 * 2));  // 19 tiles of 32 rows
  Mat<float> expected(600, 2);
  MatRef<float> er(expected);
  bf16_gemm_tiles(*weights.find(w), x, er, 1.0f, 0.0f, 0, weights.find(w)->tiles());
  {
    const ScopedBf16Weights scope(&weights);
    EXPECT_EQ(active_bf16_weights(), &weights);
    const Mat<float> low = matmul<float>(w, false, x, false);
    EXPECT_EQ(low, expected);  // split over both cores or not, the same sums
    EXPECT_NE(low, fp32);
    EXPECT_LT((low - fp32).cwiseAbs().maxCoeff(), 0.05f);
    // Not taken: more than 16 columns, a transposed A, a matrix that was not registered.
    EXPECT_EQ(matmul<float>(w, false, wide, false), matmul<float>(Mat<float>(w), false, wide, false));
    const Mat<float> y = random_float(600, 2, 10);
    const Mat<float> wt_y = matmul<float>(w, true, y, false);
    {
      const ScopedBf16Weights none(nullptr);
      EXPECT_EQ(matmul<float>(w, true, y, false), wt_y);
    }
    const Mat<float> other = w;
    EXPECT_EQ(matmul<float>(other, false, x, false), fp32);
  }
  EXPECT_EQ(active_bf16_weights(), nullptr);
  EXPECT_EQ(matmul<float>(w, false, x, false), fp32);
}

}  // namespace
}  // namespace aben::nn
