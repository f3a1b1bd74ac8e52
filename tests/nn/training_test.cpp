// Adam, clipping, a composite network's gradients, and a small network fitting a toy task.
#include <gtest/gtest.h>

#include "aben/nn/activations.hpp"
#include "aben/nn/adam.hpp"
#include "aben/nn/batchnorm.hpp"
#include "aben/nn/conv.hpp"
#include "aben/nn/gradcheck.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/loss.hpp"
#include "aben/nn/pooling.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::random_mat;

TEST(Adam, FirstTwoStepsMatchHandComputedValues) {
  ParamStore<double> store(1);
  auto p = store.add("p", 2, 1, Init::zeros());
  p.value() << 1.0, -2.0;
  Adam<double> adam(store);  // lr 1e-4, b1 0.7, b2 0.99999, eps 1e-8
  const double lr = 1e-4, b1 = 0.7, b2 = 0.99999, eps = 1e-8;
  const double g1[2] = {0.5, -0.1}, g2[2] = {-0.3, 0.2};
  double expect[2] = {1.0, -2.0};
  double m[2] = {0, 0}, v[2] = {0, 0};
  for (int t = 1; t <= 2; ++t) {
    const double* g = t == 1 ? g1 : g2;
    store.zero_grad();
    p.grad() << g[0], g[1];
    adam.step();
    for (int i = 0; i < 2; ++i) {
      m[i] = b1 * m[i] + (1 - b1) * g[i];
      v[i] = b2 * v[i] + (1 - b2) * g[i] * g[i];
      const double mhat = m[i] / (1 - std::pow(b1, t)), vhat = v[i] / (1 - std::pow(b2, t));
      expect[i] -= lr * mhat / (std::sqrt(vhat) + eps);
    }
    EXPECT_NEAR(p.value()(0, 0), expect[0], 1e-15) << "step " << t;
    EXPECT_NEAR(p.value()(1, 0), expect[1], 1e-15) << "step " << t;
  }
  // Step 1 of Adam with bias correction moves each parameter by about lr * sign(g).
  EXPECT_EQ(adam.steps(), 2);
  // Literal values of step 1, worked out by hand: m1 = 0.3 g, v1 = 1e-5 g^2, mhat = g, vhat = g^2.
  ParamStore<double> s2(1);
  auto q = s2.add("q", 1, 1, Init::constant(1.0));
  Adam<double> a2(s2);
  q.grad()(0, 0) = 0.5;
  a2.step();
  EXPECT_NEAR(q.value()(0, 0), 1.0 - 1e-4 * 0.5 / (0.5 + 1e-8), 1e-15);
}

TEST(Adam, LeavesNonTrainableBuffersAlone) {
  ParamStore<float> store(1);
  auto w = store.add("w", 3, 1, Init::ones());
  auto run = store.add_buffer("run", 3, 1, Init::ones());
  w.grad().setConstant(1.0f);
  Adam<float> adam(store, {.lr = 0.1});
  adam.step();
  EXPECT_LT(w.value()(0, 0), 1.0f);
  EXPECT_EQ(run.value()(0, 0), 1.0f);
}

TEST(ClipGradNorm, ScalesToTheMaximumAndReportsThePreviousNorm) {
  ParamStore<double> store(1);
  auto a = store.add("a", 1, 2, Init::zeros());
  auto b = store.add("b", 1, 1, Init::zeros());
  a.grad() << 3, 0;
  b.grad() << 4;
  EXPECT_NEAR(clip_grad_norm(store, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(store.grad_norm(), 1.0, 1e-9);
  EXPECT_NEAR(a.grad()(0, 0), 0.6, 1e-9);
  EXPECT_NEAR(clip_grad_norm(store, 10.0), 1.0, 1e-9);  // below the maximum: unchanged
  EXPECT_NEAR(b.grad()(0, 0), 0.8, 1e-9);
}

// conv3x3 -> BN (training) -> ReLU -> GAP -> Linear -> softmax CE with a padded target.
struct TinyConvNet {
  ParamStore<double> store{11};
  Conv2d<double> conv{store, "conv", 2, 4, 3, 1, 1};
  BatchNorm<double> bn{store, "bn", 4};
  Linear<double> fc{store, "fc", 4, 3};
  Spatial in{4, 4};

  double loss(const Mat<double>& x, const std::vector<int>& t, bool backward, Mat<double>* dx) {
    Conv2d<double>::Cache c1;
    BatchNorm<double>::Cache c2;
    Linear<double>::Cache c3;
    const Mat<double> a = conv.forward(x, in, backward ? &c1 : nullptr);
    const Mat<double> b = bn.forward(a, true, backward ? &c2 : nullptr);
    const Mat<double> r = relu_forward(b);
    const Mat<double> g = global_avg_pool_forward(r, in.pixels());
    const Mat<double> logits = fc.forward(g, backward ? &c3 : nullptr);
    Mat<double> dlogits;
    const double l = softmax_cross_entropy_mean<double>(logits, t, -1, backward ? &dlogits : nullptr);
    if (backward) {
      const Mat<double> dg = fc.backward(dlogits, c3);
      const Mat<double> dr = global_avg_pool_backward<double>(dg, in.pixels());
      const Mat<double> db = relu_backward<double>(dr, r);
      const Mat<double> da = bn.backward(db, c2);
      const Mat<double> d = conv.backward(da, c1);
      if (dx) *dx = d;
    }
    return l;
  }
};

TEST(CompositeNetwork, ConvBnReluGapLinearCrossEntropyGradientsMatch) {
  TinyConvNet net;
  Rng rng(12);
  Mat<double> x = random_mat(2, 16 * 3, rng);
  const std::vector<int> t = {2, -1, 0};
  net.store.zero_grad();
  Mat<double> dx;
  net.loss(x, t, true, &dx);
  auto f = [&] { return net.loss(x, t, false, nullptr); };
  for (const auto& e : net.store.entries()) {
    if (!e.trainable) continue;
    auto p = net.store.find(e.name);
    const Mat<double> g = p.grad();
    auto r = check_gradient(f, p.value(), g);
    EXPECT_TRUE(r.ok()) << e.name << ": " << r.describe();
  }
  auto rx = check_gradient(f, x, dx);
  EXPECT_TRUE(rx.ok()) << "input: " << rx.describe();
}

TEST(Training, SmallNetworkFitsAToyTask) {
  // Two-layer MLP learns which quadrant a 2-D point lies in (4 classes), in float.
  ParamStore<float> store(3);
  Linear<float> fc1(store, "fc1", 2, 32), fc2(store, "fc2", 32, 4);
  Adam<float> adam(store, {.lr = 1e-2});
  Rng rng(8);
  const Index n = 64;
  Mat<float> x(2, n);
  std::vector<int> t(static_cast<std::size_t>(n));
  for (Index j = 0; j < n; ++j) {
    x(0, j) = static_cast<float>(rng.uniform(-1, 1));
    x(1, j) = static_cast<float>(rng.uniform(-1, 1));
    t[static_cast<std::size_t>(j)] = (x(0, j) > 0 ? 1 : 0) + (x(1, j) > 0 ? 2 : 0);
  }
  double first = 0, last = 0;
  for (int it = 0; it < 300; ++it) {
    Linear<float>::Cache c1, c2;
    const Mat<float> h = relu_forward<float>(fc1.forward(x, &c1));
    const Mat<float> logits = fc2.forward(h, &c2);
    Mat<float> d;
    const double l = softmax_cross_entropy_mean<float>(logits, t, -1, &d);
    if (it == 0) first = l;
    last = l;
    store.zero_grad();
    fc1.backward(relu_backward<float>(fc2.backward(d, c2), h), c1);
    clip_grad_norm(store, 5.0);
    adam.step();
  }
  EXPECT_LT(last, 0.1 * first) << "loss " << first << " -> " << last;
}

}  // namespace
}  // namespace aben::nn
