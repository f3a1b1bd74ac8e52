#include "nn/gemm.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::random_mat;

class GemmTest : public ::testing::TestWithParam<GemmBackend> {
 protected:
  void TearDown() override { set_gemm_backend(GemmBackend::kAuto); }
};

TEST_P(GemmTest, MatchesNaiveProductForEveryTransposeCombination) {
  set_gemm_backend(GetParam());
  Rng rng(3);
  const Index m = 7, n = 5, k = 9;
  for (bool ta : {false, true}) {
    for (bool tb : {false, true}) {
      Mat<double> a = ta ? random_mat(k, m, rng) : random_mat(m, k, rng);
      Mat<double> b = tb ? random_mat(n, k, rng) : random_mat(k, n, rng);
      Mat<double> c = random_mat(m, n, rng);
      Mat<double> expect = c * 0.5;
      for (Index i = 0; i < m; ++i)
        for (Index j = 0; j < n; ++j)
          for (Index p = 0; p < k; ++p)
            expect(i, j) += 2.0 * (ta ? a(p, i) : a(i, p)) * (tb ? b(j, p) : b(p, j));
      gemm<double>(a, ta, b, tb, c, 2.0, 0.5);
      EXPECT_LT((c - expect).cwiseAbs().maxCoeff(), 1e-12) << "ta=" << ta << " tb=" << tb;
    }
  }
}

TEST_P(GemmTest, WorksOnBlocksWithAnOuterStride) {
  set_gemm_backend(GetParam());
  Rng rng(4);
  Mat<float> w = random_mat(6, 10, rng).cast<float>();  // [A | B] side by side
  Mat<float> x = random_mat(4, 3, rng).cast<float>();
  Mat<float> out = Mat<float>::Zero(8, 3);
  gemm<float>(w.rightCols(4), false, x, false, out.topRows(6));
  Mat<float> expect = w.rightCols(4) * x;
  EXPECT_LT((out.topRows(6) - expect).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_EQ(out.bottomRows(2).cwiseAbs().maxCoeff(), 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Backends, GemmTest,
                         ::testing::Values(GemmBackend::kAuto, GemmBackend::kBlas, GemmBackend::kEigen));

TEST(Gemm, RejectsMismatchedShapesWithTheShapesInTheMessage) {
  Mat<float> a(3, 4), b(5, 2), c(3, 2);
  try {
    gemm<float>(a, false, b, false, c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(3, 4)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aben::nn
