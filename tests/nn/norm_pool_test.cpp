#include <gtest/gtest.h>

#include "aben/nn/batchnorm.hpp"
#include "aben/nn/dropout.hpp"
#include "aben/nn/embedding.hpp"
#include "aben/nn/gradcheck.hpp"
#include "aben/nn/pooling.hpp"
#include "layer_gradient.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::expect_layer_gradients_match;
using testing::project;
using testing::random_mat;

void check_bn(bool training) {
  ParamStore<double> store(2);
  BatchNorm<double> bn(store, "bn", 3);
  Rng rng(3);
  bn.weight().value() = random_mat(3, 1, rng) + Mat<double>::Constant(3, 1, 1.5);
  bn.bias().value() = random_mat(3, 1, rng);
  bn.running_mean().value() = random_mat(3, 1, rng);
  bn.running_var().value() = random_mat(3, 1, rng) + Mat<double>::Constant(3, 1, 2.0);
  Mat<double> x = random_mat(3, 8, rng, 2.0);  // e.g. (C, H*W*B) with 4 pixels and B = 2
  const Mat<double> r = random_mat(3, 8, rng);
  expect_layer_gradients_match<BatchNorm<double>>(
      store, bn, x, r, [&](const Mat<double>& in, auto* cache) { return bn.forward(in, training, cache); });
}

TEST(BatchNorm, TrainingModeGradientsMatchCentralDifferences) { check_bn(true); }
TEST(BatchNorm, InferenceModeGradientsMatchCentralDifferences) { check_bn(false); }

TEST(BatchNorm, NormalisesPerRowAndUpdatesRunningStatistics) {
  ParamStore<double> store(1);
  BatchNorm<double> bn(store, "bn", 2, 0.1, 1e-5);
  Mat<double> x(2, 4);
  x << 1, 2, 3, 4,  //
      10, 10, 10, 10;
  const Mat<double> y = bn.forward(x, true);
  // Row 0: mean 2.5, biased var 1.25.
  EXPECT_NEAR(y(0, 0), (1 - 2.5) / std::sqrt(1.25 + 1e-5), 1e-12);
  EXPECT_NEAR(y(1, 2), 0.0, 1e-12);
  EXPECT_NEAR(bn.running_mean().value()(0, 0), 0.1 * 2.5, 1e-12);
  EXPECT_NEAR(bn.running_var().value()(0, 0), 0.9 + 0.1 * (1.25 * 4 / 3), 1e-12);
  EXPECT_NEAR(bn.running_mean().value()(1, 0), 1.0, 1e-12);
  // Inference uses the running statistics.
  const Mat<double> z = bn.forward(x, false);
  EXPECT_NEAR(z(0, 0), (1 - 0.25) / std::sqrt(bn.running_var().value()(0, 0) + 1e-5), 1e-12);
  EXPECT_FALSE(bn.running_mean().trainable());
  EXPECT_THROW(bn.forward(Mat<double>::Ones(2, 1), true), std::invalid_argument);
}

TEST(Pooling, GlobalAveragePoolValuesAndGradient) {
  Mat<double> x(2, 6);    // 3 pixels, 2 samples
  x << 1, 2, 3, 4, 5, 6,  //
      0, 0, 3, 1, 1, 1;
  const Mat<double> y = global_avg_pool_forward(x, 3);
  EXPECT_DOUBLE_EQ(y(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(y(0, 1), 5.0);
  EXPECT_DOUBLE_EQ(y(1, 0), 1.0);
  Rng rng(1);
  Mat<double> xr = random_mat(3, 12, rng);
  const Mat<double> r = random_mat(3, 3, rng);
  const Mat<double> dx = global_avg_pool_backward<double>(r, 4);
  auto res = check_gradient([&] { return project(global_avg_pool_forward(xr, 4), r); }, xr, dx);
  EXPECT_TRUE(res.ok()) << res.describe();
}

TEST(Pooling, AvgPool2x2ValuesAndGradient) {
  // One channel, 3x3 image (floor mode: 2x2 pooling, stride 2 -> 1x1; stride 1 -> 2x2).
  Mat<double> x(1, 9);
  x << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  EXPECT_EQ(avg_pool2d_output({3, 3}, 2, 2), (Spatial{1, 1}));
  EXPECT_DOUBLE_EQ(avg_pool2d_forward(x, {3, 3}, 2, 2)(0, 0), (1 + 2 + 4 + 5) / 4.0);
  const Mat<double> y1 = avg_pool2d_forward(x, {3, 3}, 2, 1);
  EXPECT_DOUBLE_EQ(y1(0, 3), (5 + 6 + 8 + 9) / 4.0);
  Rng rng(2);
  for (Index stride : {1, 2}) {
    const Spatial in{7, 7};
    const Spatial out = avg_pool2d_output(in, 2, stride);
    Mat<double> xr = random_mat(3, in.pixels() * 2, rng);
    const Mat<double> r = random_mat(3, out.pixels() * 2, rng);
    const Mat<double> dx = avg_pool2d_backward<double>(r, in, 2, stride);
    auto res = check_gradient([&] { return project(avg_pool2d_forward(xr, in, 2, stride), r); }, xr, dx);
    EXPECT_TRUE(res.ok()) << "stride " << stride << ": " << res.describe();
  }
}

TEST(Broadcast, AddPerSampleAndScaleColumnsGradients) {
  Rng rng(3);
  const Index c = 3, pixels = 4, batch = 2;
  Mat<double> x = random_mat(c, pixels * batch, rng);
  Mat<double> v = random_mat(c, batch, rng);
  Mat<double> a = random_mat(1, pixels * batch, rng);
  const Mat<double> r = random_mat(c, pixels * batch, rng);
  EXPECT_DOUBLE_EQ(add_per_sample(x, v, pixels)(1, 5), x(1, 5) + v(1, 1));
  const Mat<double> dv = sum_pixels<double>(r, pixels);
  auto rv = check_gradient([&] { return project(add_per_sample(x, v, pixels), r); }, v, dv);
  EXPECT_TRUE(rv.ok()) << rv.describe();
  Mat<double> dx, da;
  scale_columns_backward<double>(r, x, a, &dx, &da);
  auto rx = check_gradient([&] { return project(scale_columns(x, a), r); }, x, dx);
  auto ra = check_gradient([&] { return project(scale_columns(x, a), r); }, a, da);
  EXPECT_TRUE(rx.ok()) << rx.describe();
  EXPECT_TRUE(ra.ok()) << ra.describe();
}

TEST(Dropout, IsDeterministicFromTheSeedAndScalesKeptValues) {
  Dropout<double> d1(0.5, 42), d2(0.5, 42), d3(0.5, 43);
  const Mat<double> x = Mat<double>::Ones(20, 20);
  const Mat<double> y1 = d1.forward(x, true), y2 = d2.forward(x, true), y3 = d3.forward(x, true);
  EXPECT_EQ(y1, y2);
  EXPECT_NE(y1, y3);
  EXPECT_TRUE(((y1.array() == 0) || (y1.array() == 2)).all());
  const double kept = (y1.array() > 0).cast<double>().mean();
  EXPECT_NEAR(kept, 0.5, 0.1);
  EXPECT_EQ(d1.forward(x, false), x);
  EXPECT_THROW(Dropout<float>(1.0), std::invalid_argument);
}

TEST(Dropout, GradientMatchesCentralDifferencesForAFixedMask) {
  Rng rng(4);
  Mat<double> x = random_mat(5, 6, rng);
  const Mat<double> r = random_mat(5, 6, rng);
  Dropout<double> d(0.3, 7);
  Dropout<double>::Cache cache;
  d.forward(x, true, &cache);
  const Mat<double> dx = d.backward(r, cache);
  auto loss = [&] {
    Dropout<double> same(0.3, 7);  // same seed -> same mask
    return project(same.forward(x, true), r);
  };
  auto res = check_gradient(loss, x, dx);
  EXPECT_TRUE(res.ok()) << res.describe();
}

TEST(Embedding, GathersColumnsAndScatterAddsGradients) {
  ParamStore<double> store(1);
  Embedding<double> emb(store, "emb", 5, 3);
  Rng rng(2);
  const Mat<double> table = random_mat(3, 5, rng);
  emb.set_weights(table);
  const std::vector<int> ids = {4, 1, 4};
  const Mat<double> y = emb.forward(ids);
  EXPECT_EQ(y.col(0), table.col(4));
  EXPECT_EQ(y.col(1), table.col(1));
  const Mat<double> r = random_mat(3, 3, rng);
  store.zero_grad();
  emb.backward(r, ids);
  const Mat<double> de = emb.weight().grad();
  auto res = check_gradient([&] { return project(emb.forward(ids), r); }, emb.weight().value(), de);
  EXPECT_TRUE(res.ok()) << res.describe();
  EXPECT_LT((de.col(4) - (r.col(0) + r.col(2))).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(emb.forward(std::vector<int>{5}), std::invalid_argument);
  EXPECT_THROW(emb.set_weights(Mat<double>::Zero(5, 3)), std::invalid_argument);
}

TEST(Embedding, FrozenTableHasNoGradientAndIsNotTrainable) {
  ParamStore<float> store(1);
  Embedding<float> emb(store, "bert", 10, 4, /*trainable=*/false);
  EXPECT_FALSE(emb.weight().trainable());
  EXPECT_EQ(store.size(), 0);
  emb.backward(Mat<float>::Ones(4, 2), std::vector<int>{1, 2});  // no-op, no throw
  EXPECT_EQ(emb.forward(std::vector<int>{3}).rows(), 4);
}

}  // namespace
}  // namespace aben::nn
