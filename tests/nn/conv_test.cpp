#include "aben/nn/conv.hpp"

#include <gtest/gtest.h>

#include "layer_gradient.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::expect_layer_gradients_match;
using testing::random_mat;

TEST(Conv2d, ForwardMatchesHandComputedValues) {
  // 2 input channels, 1 output, 3x3 kernel, padding 1, one 2x2 image.
  ParamStore<double> store(1);
  Conv2d<double> conv(store, "conv", 2, 1, 3, 1, 1);
  auto w = conv.weight().value();  // (1, 9*2), column (ky*3 + kx)*2 + c
  w.setZero();
  w(0, (0 * 3 + 1) * 2 + 0) = 1.0;   // channel 0: the pixel above (ky = 0, kx = 1)
  w(0, (1 * 3 + 1) * 2 + 1) = 10.0;  // channel 1: the pixel itself
  w(0, (1 * 3 + 2) * 2 + 0) = 0.5;   // channel 0: the pixel to the right (ky = 1, kx = 2)
  conv.bias().value()(0, 0) = 0.25;
  Mat<double> x(2, 4);  // columns: pixels (0,0) (0,1) (1,0) (1,1)
  x << 1, 2, 3, 4,      // channel 0
      5, 6, 7, 8;       // channel 1
  const Mat<double> y = conv.forward(x, {2, 2});
  ASSERT_EQ(y.rows(), 1);
  ASSERT_EQ(y.cols(), 4);
  // y(p) = above(ch0) + 10 * ch1(p) + 0.5 * right(ch0) + 0.25
  EXPECT_DOUBLE_EQ(y(0, 0), 0 + 50 + 0.5 * 2 + 0.25);
  EXPECT_DOUBLE_EQ(y(0, 1), 0 + 60 + 0 + 0.25);
  EXPECT_DOUBLE_EQ(y(0, 2), 1 + 70 + 0.5 * 4 + 0.25);
  EXPECT_DOUBLE_EQ(y(0, 3), 2 + 80 + 0 + 0.25);
  EXPECT_EQ(conv.output_size({2, 2}), (Spatial{2, 2}));
}

struct ConvCase {
  Index in_c, out_c, k, stride, pad, h, w, batch;
};

class Conv2dGrad : public ::testing::TestWithParam<ConvCase> {};

TEST_P(Conv2dGrad, GradientsMatchCentralDifferences) {
  const ConvCase p = GetParam();
  ParamStore<double> store(3);
  Conv2d<double> conv(store, "conv", p.in_c, p.out_c, p.k, p.stride, p.pad);
  Rng rng(4);
  Mat<double> x = random_mat(p.in_c, p.h * p.w * p.batch, rng);
  const Spatial out = conv.output_size({p.h, p.w});
  const Mat<double> r = random_mat(p.out_c, out.pixels() * p.batch, rng);
  ASSERT_EQ(conv.forward(x, {p.h, p.w}).cols(), out.pixels() * p.batch);
  expect_layer_gradients_match<Conv2d<double>>(store, conv, x, r, [&](const Mat<double>& in, auto* cache) {
    return conv.forward(in, {p.h, p.w}, cache);
  });
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conv2dGrad,
                         ::testing::Values(ConvCase{3, 4, 3, 1, 1, 5, 4, 2},    // 3x3 same padding
                                           ConvCase{2, 3, 3, 2, 1, 5, 5, 2},    // stride 2
                                           ConvCase{4, 2, 1, 1, 0, 3, 3, 3},    // 1x1 (one GEMM)
                                           ConvCase{2, 2, 3, 1, 0, 4, 4, 1}));  // valid padding

TEST(Conv1d, GradientsMatchCentralDifferences) {
  ParamStore<double> store(5);
  Conv1d<double> conv(store, "lab.conv1", 3, 4, 3, 1);
  Rng rng(6);
  const Index length = 6, batch = 2;
  Mat<double> x = random_mat(3, length * batch, rng);
  ASSERT_EQ(conv.output_length(length), length);
  const Mat<double> r = random_mat(4, length * batch, rng);
  expect_layer_gradients_match<Conv1d<double>>(
      store, conv, x, r, [&](const Mat<double>& in, auto* cache) { return conv.forward(in, length, cache); });
}

TEST(Conv1d, ForwardMatchesHandComputedValuesAndKeepsSamplesApart) {
  ParamStore<double> store(1);
  Conv1d<double> conv(store, "c", 1, 1, 3, 1);
  conv.weight().value() << 1, 2, 3;  // taps t-1, t, t+1
  conv.bias().value()(0, 0) = 0;
  Mat<double> x(1, 6);
  x << 1, 2, 3, 10, 20, 30;  // two samples of length 3
  const Mat<double> y = conv.forward(x, 3);
  EXPECT_DOUBLE_EQ(y(0, 0), 0 * 1 + 1 * 2 + 2 * 3);
  EXPECT_DOUBLE_EQ(y(0, 1), 1 * 1 + 2 * 2 + 3 * 3);
  EXPECT_DOUBLE_EQ(y(0, 2), 2 * 1 + 3 * 2 + 0);
  EXPECT_DOUBLE_EQ(y(0, 3), 0 + 10 * 2 + 20 * 3);  // no leak from sample 0
}

TEST(Conv2d, RejectsInputsThatDoNotMatchTheGeometry) {
  ParamStore<float> store(1);
  Conv2d<float> conv(store, "vab.conv1", 4, 4, 3, 1, 1);
  try {
    conv.forward(Mat<float>::Zero(4, 10), {3, 3});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vab.conv1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(conv.forward(Mat<float>::Zero(3, 9), {3, 3}), std::invalid_argument);
}

}  // namespace
}  // namespace aben::nn
