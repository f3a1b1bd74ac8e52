#include "aben/nn/loss.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "aben/nn/gradcheck.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::random_mat;

TEST(SoftmaxCrossEntropy, MatchesHandComputedLossWithPadding) {
  Mat<double> l(3, 3);
  l << 1, 0, 5, 2, 0, 5, 3, 0, 5;
  Mat<double> d;
  const std::vector<int> padded = {2, 1, -1};  // pad_id -1: column 2 is padding
  const auto r = softmax_cross_entropy<double>(l, padded, -1, 1.0, &d);
  const double lse0 = std::log(std::exp(1.0) + std::exp(2.0) + std::exp(3.0));
  EXPECT_EQ(r.count, 2);
  EXPECT_NEAR(r.loss_sum, (lse0 - 3) + std::log(3.0), 1e-12);
  EXPECT_NEAR(r.mean(), r.loss_sum / 2, 1e-15);
  EXPECT_NEAR(d(2, 0), std::exp(3 - lse0) - 1, 1e-12);
  EXPECT_NEAR(d(1, 1), 1.0 / 3 - 1, 1e-12);
  EXPECT_EQ(d.col(2).cwiseAbs().sum(), 0.0);
}

TEST(SoftmaxCrossEntropy, TokenMeanGradientMatchesCentralDifferences) {
  Rng rng(2);
  Mat<double> l = random_mat(7, 6, rng, 3.0);
  const std::vector<int> t = {3, 0, 6, 0, 1, 5};  // pad_id 0: two columns masked
  Mat<double> d;
  softmax_cross_entropy_mean<double>(l, t, 0, &d);
  auto res = check_gradient([&] { return softmax_cross_entropy_mean<double>(l, t, 0, nullptr); }, l, d);
  EXPECT_TRUE(res.ok()) << res.describe();
  EXPECT_EQ(d.col(1).cwiseAbs().sum(), 0.0);
}

TEST(SoftmaxCrossEntropy, StepwiseScaledLossesAddUpToTheSequenceTokenMean) {
  Rng rng(3);
  const Mat<double> a = random_mat(5, 2, rng), b = random_mat(5, 2, rng);
  const std::vector<int> ta = {1, 2}, tb = {4, -1};
  const Index n = count_tokens(ta, -1) + count_tokens(tb, -1);
  ASSERT_EQ(n, 3);
  Mat<double> both(5, 4);
  both << a, b;
  const std::vector<int> tall = {1, 2, 4, -1};
  const double mean_all = softmax_cross_entropy_mean<double>(both, tall, -1, nullptr);
  Mat<double> da, db;
  const auto ra = softmax_cross_entropy<double>(a, ta, -1, 1.0 / 3, &da);
  const auto rb = softmax_cross_entropy<double>(b, tb, -1, 1.0 / 3, &db);
  EXPECT_NEAR((ra.loss_sum + rb.loss_sum) / 3, mean_all, 1e-12);
  Mat<double> dall;
  softmax_cross_entropy_mean<double>(both, tall, -1, &dall);
  EXPECT_LT((dall.leftCols(2) - da).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(SoftmaxCrossEntropy, ColumnWeightsScaleEachColumnsLossAndGradient) {
  Rng rng(4);
  Mat<double> l = random_mat(6, 4, rng, 2.0);
  const std::vector<int> t = {2, 5, -1, 0};             // column 2 is padding
  const std::vector<double> w = {0.5, -1.5, 7.0, 2.0};  // negative: a policy gradient's push down
  Mat<double> d, d1;
  const auto r = softmax_cross_entropy<double>(l, t, -1, 0.25, &d, w);
  const auto r1 = softmax_cross_entropy<double>(l, t, -1, 0.25, &d1);
  EXPECT_EQ(r.count, 3);
  double expected = 0;
  for (Index j : {0, 1, 3}) {
    Mat<double> one = l.col(j);
    const std::vector<int> tj = {t[static_cast<std::size_t>(j)]};
    expected +=
        w[static_cast<std::size_t>(j)] * softmax_cross_entropy<double>(one, tj, -1, 1.0, nullptr).loss_sum;
    EXPECT_LT((d.col(j) - w[static_cast<std::size_t>(j)] * d1.col(j)).cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_NEAR(r.loss_sum, expected, 1e-12);
  EXPECT_NE(r.loss_sum, r1.loss_sum);
  EXPECT_EQ(d.col(2).cwiseAbs().sum(), 0.0);
  auto res = check_gradient(
      [&] { return 0.25 * softmax_cross_entropy<double>(l, t, -1, 1.0, nullptr, w).loss_sum; }, l, d);
  EXPECT_TRUE(res.ok()) << res.describe();
  const std::vector<double> too_few = {1.0, 2.0};
  EXPECT_THROW(softmax_cross_entropy<double>(l, t, -1, 1.0, nullptr, too_few), std::invalid_argument);
}

TEST(SoftmaxCrossEntropy, RejectsOutOfRangeTargetsNamingTheColumn) {
  Mat<float> l = Mat<float>::Zero(4, 2);
  const std::vector<int> t = {1, 9};
  try {
    softmax_cross_entropy<float>(l, t, -1, 1.0f, nullptr);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("column 1"), std::string::npos) << e.what();
  }
  const std::vector<int> short_t = {1};
  EXPECT_THROW(softmax_cross_entropy<float>(l, short_t, -1, 1.0f, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace aben::nn
