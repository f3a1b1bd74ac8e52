#include "aben/nn/activations.hpp"

#include <gtest/gtest.h>

#include "aben/nn/gradcheck.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::project;
using testing::random_mat;

using Fwd = Mat<double> (*)(const Mat<double>&);
using Bwd = Mat<double> (*)(const Mat<double>&, const Mat<double>&);

void check_activation(Fwd fwd, Bwd bwd, const char* name) {
  Rng rng(11);
  Mat<double> x = random_mat(6, 5, rng, 2.0);
  const Mat<double> r = random_mat(6, 5, rng);
  const Mat<double> y = fwd(x);
  const Mat<double> dx = bwd(r, y);
  auto res = check_gradient([&] { return project(fwd(x), r); }, x, dx);
  EXPECT_TRUE(res.ok()) << name << ": " << res.describe();
}

TEST(Activations, ReluGradientMatches) {
  check_activation(&relu_forward<double>, &relu_backward<double>, "relu");
}
TEST(Activations, SigmoidGradientMatches) {
  check_activation(&sigmoid_forward<double>, &sigmoid_backward<double>, "sigmoid");
}
TEST(Activations, TanhGradientMatches) {
  check_activation(&tanh_forward<double>, &tanh_backward<double>, "tanh");
}

TEST(Activations, ForwardValues) {
  Mat<double> x(1, 3);
  x << -1, 0, 2;
  EXPECT_EQ(relu_forward(x), (Mat<double>(1, 3) << 0, 0, 2).finished());
  EXPECT_NEAR(sigmoid_forward(x)(0, 1), 0.5, 1e-15);
  EXPECT_NEAR(sigmoid_forward(x)(0, 2), 1.0 / (1.0 + std::exp(-2.0)), 1e-15);
  EXPECT_NEAR(tanh_forward(x)(0, 0), std::tanh(-1.0), 1e-15);
}

TEST(Activations, ReluGradcheckSkipsTheKink) {
  Mat<double> x(1, 2);
  x << 1e-8, 0.5;  // the first entry sits on the kink for a step of 1e-6
  const Mat<double> r = Mat<double>::Ones(1, 2);
  const Mat<double> dx = relu_backward<double>(r, relu_forward(x));
  auto res = check_gradient([&] { return project(relu_forward<double>(x), r); }, x, dx);
  EXPECT_EQ(res.skipped, 1);
  EXPECT_EQ(res.checked, 1);
  EXPECT_TRUE(res.ok()) << res.describe();
}

TEST(Activations, SoftmaxColumnsSumToOneAndAreStableForLargeLogits) {
  Mat<float> l(3, 2);
  l << 1000, 1, 1000, 2, 1000, 3;
  const Mat<float> p = softmax(l);
  EXPECT_NEAR(p(0, 0), 1.0f / 3, 1e-6);
  EXPECT_NEAR(p.col(1).sum(), 1.0f, 1e-6);
  const Mat<float> lp = log_softmax(l);
  EXPECT_NEAR(lp(2, 1), 3 - std::log(std::exp(1.0) + std::exp(2.0) + std::exp(3.0)), 1e-5);
}

}  // namespace
}  // namespace aben::nn
