#include "aben/nn/lstm.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "aben/nn/gradcheck.hpp"
#include "test_util.hpp"

namespace aben::nn {
namespace {

using testing::project;
using testing::random_mat;

double sig(double v) { return 1.0 / (1.0 + std::exp(-v)); }

TEST(Lstm, OneStepMatchesHandComputedValues) {
  ParamStore<double> store(1);
  Lstm<double> lstm(store, "lstm", 1, 1, 1);
  // Rows i, f, g, o; columns [w_x, w_h].
  lstm.weight(0).value() << 0.5, -0.25,  //
      1.0, 0.5,                          //
      -1.5, 2.0,                         //
      0.25, 1.0;
  lstm.bias(0).value() << 0.1, 0.2, 0.3, -0.4;
  LstmState<double> prev = lstm.zero_state(1);
  prev.h[0](0, 0) = 0.6;
  prev.c[0](0, 0) = -0.3;
  Mat<double> x(1, 1);
  x << 2.0;
  LstmState<double> next;
  const Mat<double> h = lstm.step_forward(x, prev, next);
  const double i = sig(0.5 * 2 - 0.25 * 0.6 + 0.1);
  const double f = sig(1.0 * 2 + 0.5 * 0.6 + 0.2);
  const double g = std::tanh(-1.5 * 2 + 2.0 * 0.6 + 0.3);
  const double o = sig(0.25 * 2 + 1.0 * 0.6 - 0.4);
  const double c = f * -0.3 + i * g;
  EXPECT_NEAR(next.c[0](0, 0), c, 1e-14);
  EXPECT_NEAR(h(0, 0), o * std::tanh(c), 1e-14);
  EXPECT_EQ(next.h[0](0, 0), h(0, 0));
}

struct LstmFixture {
  static constexpr Index kIn = 3, kHid = 4, kLayers = 2, kSteps = 4, kBatch = 2;
  ParamStore<double> store{5};
  Lstm<double> lstm{store, "dec", kIn, kHid, kLayers};
  Rng rng{9};
  std::vector<Mat<double>> xs, rs;
  LstmState<double> init;
  Mat<double> rh_final, rc_final;  // projections of the final state (exercises dstate input)

  LstmFixture() {
    for (Index t = 0; t < kSteps; ++t) {
      xs.push_back(random_mat(kIn, kBatch, rng));
      rs.push_back(random_mat(kHid, kBatch, rng));
    }
    init = lstm.zero_state(kBatch);
    for (Index l = 0; l < kLayers; ++l) {
      init.h[static_cast<std::size_t>(l)] = random_mat(kHid, kBatch, rng, 0.5);
      init.c[static_cast<std::size_t>(l)] = random_mat(kHid, kBatch, rng, 0.5);
    }
    rh_final = random_mat(kHid, kBatch, rng);
    rc_final = random_mat(kHid, kBatch, rng);
  }
  double final_term(const LstmState<double>& s) const {
    return project(s.h[0], rh_final) + project(s.c[1], rc_final);
  }
  LstmState<double> final_grad() const {
    LstmState<double> d = lstm.zero_state(kBatch);
    d.h[0] = rh_final;
    d.c[1] = rc_final;
    return d;
  }
  double sequence_loss() const {
    LstmState<double> fin;
    const auto hs = lstm.forward(xs, init, nullptr, &fin);
    double l = final_term(fin);
    for (std::size_t t = 0; t < hs.size(); ++t) l += project(hs[t], rs[t]);
    return l;
  }
  double step_loss() const {
    LstmState<double> s = init, next;
    double l = 0;
    for (std::size_t t = 0; t < xs.size(); ++t) {
      l += project(lstm.step_forward(xs[t], s, next), rs[t]);
      s = next;
    }
    return l + final_term(s);
  }
};

void check_all(LstmFixture& fx, const std::function<double()>& loss, const std::vector<Mat<double>>& dxs,
               const LstmState<double>& dinit) {
  for (Index l = 0; l < LstmFixture::kLayers; ++l) {
    const Mat<double> dw = fx.lstm.weight(l).grad(), db = fx.lstm.bias(l).grad();
    auto rw = check_gradient(loss, fx.lstm.weight(l).value(), dw);
    auto rb = check_gradient(loss, fx.lstm.bias(l).value(), db);
    EXPECT_TRUE(rw.ok()) << "layer " << l << " weight: " << rw.describe();
    EXPECT_TRUE(rb.ok()) << "layer " << l << " bias: " << rb.describe();
    auto rh =
        check_gradient(loss, fx.init.h[static_cast<std::size_t>(l)], dinit.h[static_cast<std::size_t>(l)]);
    auto rc =
        check_gradient(loss, fx.init.c[static_cast<std::size_t>(l)], dinit.c[static_cast<std::size_t>(l)]);
    EXPECT_TRUE(rh.ok()) << "layer " << l << " h0: " << rh.describe();
    EXPECT_TRUE(rc.ok()) << "layer " << l << " c0: " << rc.describe();
  }
  for (std::size_t t = 0; t < fx.xs.size(); ++t) {
    auto rx = check_gradient(loss, fx.xs[t], dxs[t]);
    EXPECT_TRUE(rx.ok()) << "x of step " << t << ": " << rx.describe();
  }
}

TEST(Lstm, SequenceGradientsMatchCentralDifferences) {
  LstmFixture fx;
  LstmSequenceCache<double> cache;
  LstmState<double> fin;
  fx.lstm.forward(fx.xs, fx.init, &cache, &fin);
  fx.store.zero_grad();
  LstmState<double> dstate = fx.final_grad();
  const auto dxs = fx.lstm.backward(fx.rs, dstate, cache);
  check_all(
      fx, [&] { return fx.sequence_loss(); }, dxs, dstate);
}

TEST(Lstm, StepByStepBpttGradientsMatchCentralDifferences) {
  LstmFixture fx;
  std::vector<LstmStepCache<double>> caches(LstmFixture::kSteps);
  LstmState<double> s = fx.init, next;
  for (std::size_t t = 0; t < fx.xs.size(); ++t) {
    fx.lstm.step_forward(fx.xs[t], s, next, &caches[t]);
    s = next;
  }
  fx.store.zero_grad();
  LstmState<double> dstate = fx.final_grad();
  std::vector<Mat<double>> dxs(fx.xs.size());
  for (std::size_t t = fx.xs.size(); t-- > 0;) dxs[t] = fx.lstm.step_backward(fx.rs[t], dstate, caches[t]);
  check_all(
      fx, [&] { return fx.step_loss(); }, dxs, dstate);
}

TEST(Lstm, StepByStepEqualsTheSequenceVersion) {
  LstmFixture fx;
  // Sequence version.
  LstmSequenceCache<double> cache;
  LstmState<double> fin_seq;
  const auto hs = fx.lstm.forward(fx.xs, fx.init, &cache, &fin_seq);
  fx.store.zero_grad();
  LstmState<double> dseq = fx.final_grad();
  const auto dxs_seq = fx.lstm.backward(fx.rs, dseq, cache);
  const std::vector<double> grads_seq(fx.store.grads(), fx.store.grads() + fx.store.size());
  // Step version.
  std::vector<LstmStepCache<double>> caches(LstmFixture::kSteps);
  LstmState<double> s = fx.init, next;
  for (std::size_t t = 0; t < fx.xs.size(); ++t) {
    const Mat<double> h = fx.lstm.step_forward(fx.xs[t], s, next, &caches[t]);
    EXPECT_LT((h - hs[t]).cwiseAbs().maxCoeff(), 1e-13) << "step " << t;
    s = next;
  }
  for (std::size_t l = 0; l < 2; ++l) {
    EXPECT_LT((s.h[l] - fin_seq.h[l]).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((s.c[l] - fin_seq.c[l]).cwiseAbs().maxCoeff(), 1e-13);
  }
  fx.store.zero_grad();
  LstmState<double> dstep = fx.final_grad();
  for (std::size_t t = fx.xs.size(); t-- > 0;) {
    const Mat<double> dx = fx.lstm.step_backward(fx.rs[t], dstep, caches[t]);
    EXPECT_LT((dx - dxs_seq[t]).cwiseAbs().maxCoeff(), 1e-12) << "dx of step " << t;
  }
  for (Index i = 0; i < fx.store.size(); ++i)
    ASSERT_NEAR(fx.store.grads()[i], grads_seq[static_cast<std::size_t>(i)], 1e-12) << "gradient entry " << i;
  for (std::size_t l = 0; l < 2; ++l) {
    EXPECT_LT((dstep.h[l] - dseq.h[l]).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((dstep.c[l] - dseq.c[l]).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Lstm, StepForwardMayUpdateTheStateInPlace) {
  LstmFixture fx;
  LstmState<double> a = fx.init, next, b = fx.init;
  for (std::size_t t = 0; t < fx.xs.size(); ++t) {
    const Mat<double> h1 = fx.lstm.step_forward(fx.xs[t], a, next);
    a = next;
    const Mat<double> h2 = fx.lstm.step_forward(fx.xs[t], b, b);  // prev and next are one object
    EXPECT_EQ(h1, h2) << "step " << t;
  }
  for (std::size_t l = 0; l < 2; ++l) EXPECT_EQ(a.c[l], b.c[l]);
}

TEST(Lstm, FloatAndDoubleAgree) {
  ParamStore<float> sf(3);
  ParamStore<double> sd(3);
  Lstm<float> lf(sf, "l", 5, 6, 3);
  Lstm<double> ld(sd, "l", 5, 6, 3);
  Rng rng(1);
  const Mat<double> x = random_mat(5, 4, rng);
  LstmState<float> nf;
  LstmState<double> nd;
  const Mat<float> hf = lf.step_forward(x.cast<float>(), {}, nf);
  const Mat<double> hd = ld.step_forward(x, {}, nd);
  EXPECT_LT((hf.cast<double>() - hd).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Lstm, RejectsAStateWithTheWrongLayerCount) {
  ParamStore<float> store(1);
  Lstm<float> lstm(store, "decoder.lstm", 2, 3, 3);
  LstmState<float> bad;
  bad.h.push_back(Mat<float>::Zero(3, 1));
  bad.c.push_back(Mat<float>::Zero(3, 1));
  LstmState<float> next;
  try {
    lstm.step_forward(Mat<float>::Zero(2, 1), bad, next);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("decoder.lstm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aben::nn
