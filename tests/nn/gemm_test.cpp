#include "aben/nn/gemm.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <thread>
#include <tuple>
#include <vector>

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
  for (auto [m, n, k] : {std::tuple<Index, Index, Index>{7, 5, 9}, {4, 11, 6}, {1, 1, 3}})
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
        EXPECT_LT((c - expect).cwiseAbs().maxCoeff(), 1e-12)
            << m << "x" << n << "x" << k << " ta=" << ta << " tb=" << tb;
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
                         ::testing::Values(GemmBackend::kAuto, GemmBackend::kBlas, GemmBackend::kEigen,
                                           GemmBackend::kEigenSplit));

TEST(Gemm, AutoPicksABackendForEveryShape) {
  const GemmBackend small = choose_backend(8, 8, 8), big = choose_backend(3072, 32, 1536);
  if (eigen_kernels_chosen()) {
    EXPECT_TRUE(eigen_kernels_are_native());
    EXPECT_EQ(small, GemmBackend::kEigen);
    EXPECT_EQ(big, GemmBackend::kEigenSplit);
  } else if (eigen_kernels_are_native() && std::getenv("ABEN_GEMM") == nullptr) {
    // Matrix-vector products stay on Eigen: a big one on both cores, a small one on one thread.
    EXPECT_EQ(choose_backend(3072, 1, 1536), GemmBackend::kEigenSplit);
    EXPECT_EQ(choose_backend(1, 1000, 768), GemmBackend::kEigenSplit);
    EXPECT_EQ(choose_backend(128, 1, 128), GemmBackend::kEigen);
    // Skinny products too (decoding one sample's convolutions: n = 9); training's go to OpenBLAS.
    EXPECT_EQ(choose_backend(512, 9, 4608), GemmBackend::kEigenSplit);
    EXPECT_EQ(small, GemmBackend::kEigen);
    EXPECT_EQ(big, GemmBackend::kBlas);
  } else {
    EXPECT_EQ(small, GemmBackend::kBlas);
    EXPECT_EQ(big, GemmBackend::kBlas);
  }
  EXPECT_STREQ(gemm_backend_name(GemmBackend::kBlas), "openblas");
}

TEST(Gemm, SplitBackendIsSafeFromSeveralThreads) {
  set_gemm_backend(GemmBackend::kEigenSplit);
  Rng rng(9);
  const Mat<float> a = random_mat(64, 48, rng).cast<float>(), b = random_mat(48, 80, rng).cast<float>();
  const Mat<float> expect = a * b;
  std::vector<std::thread> threads;
  std::atomic<int> bad{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 20; ++i) {
        Mat<float> c(64, 80);
        gemm<float>(a, false, b, false, c);
        if ((c - expect).cwiseAbs().maxCoeff() > 1e-4f) ++bad;
      }
    });
  for (auto& th : threads) th.join();
  set_gemm_backend(GemmBackend::kAuto);
  EXPECT_EQ(bad.load(), 0);
}

// Decoding's matrix-vector products run on both cores: each row is summed as on one thread, so
// the split product is the one-thread product, bit for bit (also for rows not a multiple of 2).
TEST(Gemm, SplitMatrixVectorProductEqualsTheOneThreadProduct) {
  Rng rng(10);
  for (Index m : {1000, 1001, 96}) {
    const Mat<float> a = random_mat(m, 77, rng).cast<float>(), x = random_mat(77, 1, rng).cast<float>();
    for (bool ta : {false, true}) {
      const Mat<float> at = a.transpose();
      const Mat<float>& op = ta ? at : a;
      Mat<float> one = random_mat(m, 1, rng).cast<float>(), two = one;
      set_gemm_backend(GemmBackend::kEigen);
      gemm<float>(op, ta, x, false, one, 1.0f, 1.0f);
      set_gemm_backend(GemmBackend::kEigenSplit);
      gemm<float>(op, ta, x, false, two, 1.0f, 1.0f);
      set_gemm_backend(GemmBackend::kAuto);
      EXPECT_EQ(one, two) << "m=" << m << " ta=" << ta;
    }
  }
}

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
