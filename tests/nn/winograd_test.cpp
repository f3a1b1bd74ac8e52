#include "aben/nn/winograd.hpp"

#include <gtest/gtest.h>

#include "aben/nn/gradcheck.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::project;
using testing::random_mat;

TEST(WinogradTransform, OneDimensionalTileIsTheCorrelation) {
  Rng rng(1);
  for (Index m = 2; m <= 4; ++m) {
    const WinogradTransform tf(m);
    ASSERT_EQ(tf.n, m + 2);
    const Mat<double> g = random_mat(3, 1, rng), d = random_mat(tf.n, 1, rng);
    const Mat<double> y = tf.at * ((tf.g * g).array() * (tf.bt * d).array()).matrix();
    for (Index i = 0; i < m; ++i)
      EXPECT_NEAR(y(i, 0), g(0, 0) * d(i, 0) + g(1, 0) * d(i + 1, 0) + g(2, 0) * d(i + 2, 0), 1e-12)
          << "F(" << m << ",3) y" << i;
  }
  EXPECT_THROW(WinogradTransform(5), std::invalid_argument);
}

TEST(Winograd3x3, ChoosesTheTileWithTheFewestProducts) {
  EXPECT_EQ(Winograd3x3<float>::best_tile({3, 3}), 3);  // one 5x5 tile: 25 products, not 81
  EXPECT_EQ(Winograd3x3<float>::best_tile({7, 7}), 4);  // four 6x6 tiles: 144, not 441
  EXPECT_EQ(Winograd3x3<float>::best_tile({2, 2}), 2);
}

TEST(Winograd3x3, OnlyTakesThreeByThreeSamePaddingAndLargeProducts) {
  ParamStore<float> store(1);
  Conv2d<float> big(store, "big", 128, 128, 3, 1, 1), strided(store, "s", 128, 128, 3, 2, 1),
      pointwise(store, "p", 128, 128, 1, 1, 0), narrow(store, "n", 64, 64, 3, 1, 1);
  EXPECT_TRUE(Winograd3x3<float>::worth_it(big, {7, 7}, 16));   // 4 tiles x 16: 64 columns a product
  EXPECT_FALSE(Winograd3x3<float>::worth_it(big, {3, 3}, 32));  // pooled, one tile a sample: 32
  EXPECT_TRUE(Winograd3x3<float>::worth_it(big, {3, 3}, 64));
  EXPECT_FALSE(Winograd3x3<float>::worth_it(big, {7, 7}, 1));  // decoding one sample: weights dominate
  EXPECT_FALSE(Winograd3x3<float>::worth_it(strided, {7, 7}, 32));
  EXPECT_FALSE(Winograd3x3<float>::worth_it(pointwise, {7, 7}, 32));
  EXPECT_FALSE(Winograd3x3<float>::worth_it(narrow, {7, 7}, 32));
  EXPECT_THROW(Winograd3x3<float>(strided, {7, 7}), std::invalid_argument);

  set_conv_algorithm(ConvAlgorithm::kWinograd);
  EXPECT_TRUE(Winograd3x3<float>::chosen_for(narrow, {3, 3}, 1));
  EXPECT_FALSE(Winograd3x3<float>::chosen_for(strided, {3, 3}, 32));
  set_conv_algorithm(ConvAlgorithm::kIm2col);
  EXPECT_FALSE(Winograd3x3<float>::chosen_for(big, {7, 7}, 32));
  set_conv_algorithm(ConvAlgorithm::kAuto);
  EXPECT_TRUE(Winograd3x3<float>::chosen_for(big, {7, 7}, 32));
  EXPECT_FALSE(Winograd3x3<float>::chosen_for(big, {3, 3}, 32));
}

struct MapCase {
  Index h, w, tile;
};

class Winograd3x3Equals : public ::testing::TestWithParam<MapCase> {};

// The same convolution as Conv2d's im2col, forward and backward, at every tile size and on maps
// that the tiles do not divide.
TEST_P(Winograd3x3Equals, Im2colForwardAndBackward) {
  const MapCase p = GetParam();
  const Index cin = 3, cout = 4, batch = 2;
  ParamStore<double> store(2);
  Conv2d<double> conv(store, "vab.conv2", cin, cout, 3, 1, 1);
  Rng rng(3);
  const Spatial map{p.h, p.w};
  const Mat<double> x = random_mat(cin, map.pixels() * batch, rng);
  const Mat<double> dy = random_mat(cout, map.pixels() * batch, rng);

  Conv2d<double>::Cache cache;
  const Mat<double> y_ref = conv.forward(x, map, &cache);
  store.zero_grad();
  const Mat<double> dx_ref = conv.backward(dy, cache);
  const Mat<double> dw_ref = conv.weight().grad(), db_ref = conv.bias().grad();

  Winograd3x3<double> wino(conv, map, p.tile);
  EXPECT_EQ(wino.tile(), p.tile);
  const Mat<double> y = wino.forward(x);
  EXPECT_LT((y - y_ref).cwiseAbs().maxCoeff(), 1e-12);
  store.zero_grad();
  const Mat<double> dx = wino.backward(dy, x);
  EXPECT_LT((dx - dx_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((conv.bias().grad() - db_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(conv.weight().grad().cwiseAbs().maxCoeff(), 0.0) << "the weight gradient waits for the flush";
  wino.flush_weight_grad();
  EXPECT_LT((Mat<double>(conv.weight().grad()) - dw_ref).cwiseAbs().maxCoeff(), 1e-11);
}

INSTANTIATE_TEST_SUITE_P(Maps, Winograd3x3Equals,
                         ::testing::Values(MapCase{3, 3, 3}, MapCase{7, 7, 4}, MapCase{7, 7, 2},
                                           MapCase{5, 4, 3}, MapCase{1, 1, 2}, MapCase{2, 3, 4},
                                           MapCase{4, 4, 2}));

TEST(Winograd3x3, GradientsMatchCentralDifferences) {
  const Index cin = 2, cout = 3, batch = 2;
  const Spatial map{5, 5};
  ParamStore<double> store(4);
  Conv2d<double> conv(store, "c", cin, cout, 3, 1, 1);
  Rng rng(5);
  Mat<double> x = random_mat(cin, map.pixels() * batch, rng);
  const Mat<double> r = random_mat(cout, map.pixels() * batch, rng);
  store.zero_grad();
  Winograd3x3<double> wino(conv, map, 3);
  const Mat<double> dx = wino.backward(r, x);
  wino.flush_weight_grad();
  // The loss re-transforms the weights each time, so that perturbing a weight is seen.
  auto loss = [&] { return project(Winograd3x3<double>(conv, map, 3).forward(x), r); };
  const auto rw = check_gradient(loss, conv.weight().value(), conv.weight().grad());
  const auto rb = check_gradient(loss, conv.bias().value(), conv.bias().grad());
  const auto rx = check_gradient(loss, x, dx);
  EXPECT_TRUE(rw.ok()) << "weight: " << rw.describe();
  EXPECT_TRUE(rb.ok()) << "bias: " << rb.describe();
  EXPECT_TRUE(rx.ok()) << "input: " << rx.describe();
}

TEST(Winograd3x3, AccumulatesTheWeightGradientOfEveryStepUntilTheFlush) {
  ParamStore<double> store(6);
  Conv2d<double> conv(store, "c", 3, 3, 3, 1, 1);
  Rng rng(7);
  const Spatial map{3, 3};
  const Mat<double> x1 = random_mat(3, 9, rng), x2 = random_mat(3, 18, rng);
  const Mat<double> d1 = random_mat(3, 9, rng), d2 = random_mat(3, 18, rng);
  Conv2d<double>::Cache c1, c2;
  conv.forward(x1, map, &c1);
  conv.forward(x2, map, &c2);
  store.zero_grad();
  conv.backward(d1, c1);
  conv.backward(d2, c2);
  const Mat<double> dw_ref = conv.weight().grad();
  store.zero_grad();
  Winograd3x3<double> wino(conv, map);
  wino.backward(d1, x1);
  wino.backward(d2, x2);  // another batch size in the same pass
  wino.flush_weight_grad();
  wino.flush_weight_grad();  // a second flush adds nothing
  EXPECT_LT((Mat<double>(conv.weight().grad()) - dw_ref).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Winograd3x3, FloatStaysCloseToIm2colAtTheModelsWidth) {
  ParamStore<float> store(8);
  const Index c = 64, batch = 4;
  Conv2d<float> conv(store, "vab.conv3", c, c, 3, 1, 1);
  Rng rng(9);
  for (const Spatial map : {Spatial{3, 3}, Spatial{7, 7}}) {
    const Mat<float> x = random_mat(c, map.pixels() * batch, rng).cast<float>().cwiseAbs();  // post-ReLU
    const Mat<float> y_ref = conv.forward(x, map);
    const Mat<float> y = Winograd3x3<float>(conv, map).forward(x);
    EXPECT_LT((y - y_ref).norm() / y_ref.norm(), 1e-5) << map.h << "x" << map.w;
  }
}

TEST(Winograd3x3, RejectsInputsThatDoNotMatchTheMap) {
  ParamStore<float> store(1);
  Conv2d<float> conv(store, "vab.conv2", 4, 4, 3, 1, 1);
  Winograd3x3<float> wino(conv, {3, 3});
  try {
    wino.forward(Mat<float>::Zero(4, 10));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(wino.forward(Mat<float>::Zero(3, 9)), std::invalid_argument);
  EXPECT_THROW(wino.backward(Mat<float>::Zero(4, 9), Mat<float>::Zero(4, 18)), std::invalid_argument);
}

}  // namespace
}  // namespace aben::nn
