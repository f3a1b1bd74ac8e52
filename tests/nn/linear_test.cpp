#include "aben/nn/linear.hpp"

#include <gtest/gtest.h>

#include "layer_gradient.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::expect_layer_gradients_match;
using testing::random_mat;

TEST(Linear, ForwardMatchesHandComputedValues) {
  ParamStore<float> store(1);
  Linear<float> fc(store, "fc", 2, 3);
  fc.weight().value() << 1, 2, 3, 4, 5, 6;  // rows: [1 2], [3 4], [5 6]
  fc.bias().value() << 0.5f, -1, 0;
  Mat<float> x(2, 2);
  x << 1, -1,  // sample 0 = (1, 2), sample 1 = (-1, 0.5)
      2, 0.5f;
  Mat<float> y = fc.forward(x);
  ASSERT_EQ(y.rows(), 3);
  ASSERT_EQ(y.cols(), 2);
  EXPECT_FLOAT_EQ(y(0, 0), 1 * 1 + 2 * 2 + 0.5f);
  EXPECT_FLOAT_EQ(y(1, 0), 3 * 1 + 4 * 2 - 1.0f);
  EXPECT_FLOAT_EQ(y(2, 0), 5 * 1 + 6 * 2 + 0.0f);
  EXPECT_FLOAT_EQ(y(0, 1), -1 + 2 * 0.5f + 0.5f);
  EXPECT_FLOAT_EQ(y(1, 1), -3 + 4 * 0.5f - 1.0f);
  EXPECT_FLOAT_EQ(y(2, 1), -5 + 6 * 0.5f);
}

TEST(Linear, GradientsMatchCentralDifferences) {
  ParamStore<double> store(2);
  Linear<double> fc(store, "fc", 7, 5);
  Rng rng(3);
  Mat<double> x = random_mat(7, 4, rng);
  const Mat<double> r = random_mat(5, 4, rng);
  expect_layer_gradients_match<Linear<double>>(
      store, fc, x, r, [&](const Mat<double>& in, auto* cache) { return fc.forward(in, cache); });
}

TEST(Linear, BackwardAccumulatesAcrossCalls) {
  ParamStore<double> store(2);
  Linear<double> fc(store, "fc", 3, 2);
  Rng rng(5);
  const Mat<double> x = random_mat(3, 2, rng), r = random_mat(2, 2, rng);
  Linear<double>::Cache cache;
  fc.forward(x, &cache);
  fc.backward(r, cache);
  const Mat<double> once = fc.weight().grad(), once_bias = fc.bias().grad();
  // Both gradients are non-zero (random x and r), so doubling is a real check.
  EXPECT_GT(once.cwiseAbs().minCoeff(), 1e-6);
  EXPECT_GT(once_bias.cwiseAbs().minCoeff(), 1e-6);
  fc.backward(r, cache);
  EXPECT_LT((Mat<double>(fc.weight().grad()) - 2 * once).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Mat<double>(fc.bias().grad()) - 2 * once_bias).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Linear, RejectsAWrongInputShape) {
  ParamStore<float> store(1);
  Linear<float> fc(store, "decoder.fc", 4, 2);
  try {
    fc.forward(Mat<float>::Zero(3, 2));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("decoder.fc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aben::nn
