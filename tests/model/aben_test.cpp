// The ABEN network: whole-model gradient check (double), training lowers the loss, scheduled
// sampling, empty inputs, input validation.
#include "aben/model/aben.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "aben/nn/adam.hpp"
#include "aben/nn/gradcheck.hpp"
#include "aben/nn/winograd.hpp"
#include "test_util.hpp"

namespace aben::model {
namespace {

using testing::random_batch;
using testing::step_options;
using testing::tiny_config;

// Sequences longer than N = 3 (the context window slides), shorter ones (padding), an empty one.
const std::vector<std::vector<int>> kTokens = {{5, 6, 7, 8, 9}, {10, 5}, {}};

struct GradCase {
  const char* name;
  bool pool;
  nn::Index embedding_dim;  // 0 = embed; otherwise a projected table
  bool standardise;         // standardise_features, with non-trivial statistics
  double feature_dropout;
  bool weighted = false;              // per-sample sequence weights (self-critical training), one negative,
                                      // and unequal branch weights
  const char* architecture = "aben";  // or a paper-table baseline: multi-abn, vse
  int min_tensors = 30;               // trainable tensors the architecture has at least
  bool winograd = false;              // the VAB's conv2..4 in Winograd form (forced: tiny sizes)
  bool neighbourhood = false;         // x_f with the target's neighbourhood on the map
};

// Sets the process-wide convolution algorithm for one test.
struct ScopedConvAlgorithm {
  explicit ScopedConvAlgorithm(nn::ConvAlgorithm a) { nn::set_conv_algorithm(a); }
  ~ScopedConvAlgorithm() { nn::set_conv_algorithm(nn::ConvAlgorithm::kAuto); }
};

class WholeModelGradient : public ::testing::TestWithParam<GradCase> {};

TEST_P(WholeModelGradient, EveryParameterAndInputMatchesCentralDifferences) {
  const GradCase gc = GetParam();
  const ScopedConvAlgorithm algorithm(gc.winograd ? nn::ConvAlgorithm::kWinograd
                                                  : nn::ConvAlgorithm::kIm2col);
  AbenConfig c = tiny_config();
  c.vab_avg_pool = gc.pool;
  c.embedding_dim = gc.embedding_dim;
  c.standardise_features = gc.standardise;
  c.feature_dropout = gc.feature_dropout;
  c.architecture = gc.architecture;
  c.neighbourhood = gc.neighbourhood;
  nn::ParamStore<double> store(11);
  Aben<double> model(c, store);
  if (gc.standardise) {
    const nn::Index n = c.visual_dim();
    model.set_feature_statistics(Eigen::VectorXf::LinSpaced(n, -0.5f, 0.7f),
                                 Eigen::VectorXf::LinSpaced(n, 0.4f, 2.5f));
  }
  AbenBatch<double> batch = random_batch<double>(c, kTokens, 3);
  TrainStepOptions opt = step_options(1.0, true);
  if (gc.weighted) {
    batch.weights = {0.8, -1.3, 2.0};
    opt.branches = {0.5, 0.0, 1.5};
  }
  nn::Rng rng(5);
  store.zero_grad();
  const Losses l = model.forward_backward(batch, opt, rng);
  ASSERT_TRUE(std::isfinite(l.total()));
  EXPECT_EQ(l.tokens, 5 + 2 + 0 + 3);
  auto loss = [&] {
    nn::Rng r(5);
    return model.loss(batch, opt, r).total();
  };
  EXPECT_NEAR(loss(), l.total(), 1e-12) << "loss() must evaluate the loss forward_backward differentiates";
  nn::GradCheckOptions go;
  go.max_entries = 24;
  go.step = 1e-5;  // the loss is ~7: h = 1e-6 leaves ~4e-10 of rounding noise per entry, more than the
                   // smallest gradients here (the VAB attention), h = 1e-5 keeps truncation below it
  int checked_tensors = 0;
  for (nn::Index id = 0; id < static_cast<nn::Index>(store.entries().size()); ++id) {
    const auto& e = store.entry(id);
    if (!e.trainable) continue;
    const nn::Mat<double> analytic = store.grad(id);
    auto r = nn::check_gradient(loss, store.value(id), analytic, go);
    // Absolute floor: at h = 1e-5 a central difference of a loss ~7 carries ~1.5e-10 of rounding
    // noise per entry, which is the whole error of the smallest gradients (the VAB attention's,
    // norm ~1e-5) on some GEMM backends; 1e-9 still catches a 0.01% error there.
    EXPECT_TRUE(r.ok(1e-5, 1e-9)) << e.name << ": " << r.describe();
    ++checked_tensors;
  }
  EXPECT_GE(checked_tensors, gc.min_tensors);
  const AbenBatch<double> grads = model.input_gradients();
  auto check_input = [&](nn::Mat<double>& x, const nn::Mat<double>& g, const char* what) {
    auto r = nn::check_gradient(loss, x, g, go);
    EXPECT_TRUE(r.ok()) << what << ": " << r.describe();
  };
  check_input(batch.target, grads.target, "target");
  check_input(batch.source, grads.source, "source");
  check_input(batch.relation, grads.relation, "relation");
  check_input(batch.scene, grads.scene, "scene");
  if (gc.neighbourhood) check_input(batch.neighbourhood, grads.neighbourhood, "neighbourhood");
}

INSTANTIATE_TEST_SUITE_P(
    Model, WholeModelGradient,
    ::testing::Values(GradCase{"pooled_standardised", true, 0, true, 0},
                      GradCase{"unpooled_projected", false, 4, false, 0},
                      GradCase{"feature_dropout", true, 0, true, 0.5},
                      GradCase{"sequence_weights", true, 0, true, 0, true},
                      GradCase{"multi_abn", true, 0, true, 0.5, true, "multi-abn", 20},
                      GradCase{"multi_abn_unpooled", false, 4, false, 0, false, "multi-abn", 20},
                      GradCase{"vse", true, 0, true, 0.5, true, "vse", 10},
                      GradCase{"vse_projected", false, 4, false, 0, false, "vse", 10},
                      GradCase{"winograd_pooled", true, 0, true, 0, true, "aben", 30, true},
                      GradCase{"winograd_unpooled", false, 4, false, 0, false, "aben", 30, true},
                      GradCase{"neighbourhood", true, 0, true, 0.5, true, "aben", 30, false, true}),
    [](const auto& test_case) { return std::string(test_case.param.name); });

// A training pass with the VAB's convolutions in Winograd form computes the im2col pass's losses
// and gradients: F(2,3) on the tiny preset's pooled 2x2 map, F(4,3) on its unpooled 4x4 one.
TEST(Aben, WinogradTrainingPassEqualsTheIm2colPass) {
  for (const bool pool : {true, false}) {
    AbenConfig c = tiny_config();
    c.vab_avg_pool = pool;
    nn::ParamStore<double> store(12);
    Aben<double> model(c, store);
    const AbenBatch<double> batch = random_batch<double>(c, kTokens, 6);
    auto pass = [&](nn::ConvAlgorithm a) {
      const ScopedConvAlgorithm algorithm(a);
      nn::Rng rng(2);
      store.zero_grad();
      const double loss = model.forward_backward(batch, step_options(1.0, true), rng).total();
      return std::make_pair(loss, std::vector<double>(store.grads(), store.grads() + store.size()));
    };
    const auto [loss_ref, grads_ref] = pass(nn::ConvAlgorithm::kIm2col);
    const auto [loss, grads] = pass(nn::ConvAlgorithm::kWinograd);
    EXPECT_NEAR(loss, loss_ref, 1e-12);
    double max_err = 0, max_ref = 0;
    for (std::size_t i = 0; i < grads.size(); ++i) {
      max_err = std::max(max_err, std::abs(grads[i] - grads_ref[i]));
      max_ref = std::max(max_ref, std::abs(grads_ref[i]));
    }
    EXPECT_GT(max_ref, 1e-3);
    EXPECT_LT(max_err, 1e-11) << (pool ? "pooled" : "unpooled");
    // Decoding after the pass uses the im2col convolutions with the same weights.
    const ScopedConvAlgorithm algorithm(nn::ConvAlgorithm::kWinograd);
    nn::Rng rng(2);
    const double after = model.loss(batch, step_options(1.0, true), rng).total();
    EXPECT_NEAR(after, loss_ref, 1e-12);
  }
}

TEST(Aben, FeatureStatisticsStandardiseTheCropFeatures) {
  AbenConfig c = tiny_config();
  nn::ParamStore<double> store(3);
  Aben<double> model(c, store);
  const nn::Index n = c.target_dim + c.source_dim;
  AbenBatch<double> batch = random_batch<double>(c, kTokens, 4);
  const double before = model.evaluate(batch).total();
  // Shifting every feature by its mean and scaling it by its std leaves the standardised input,
  // and so the loss, unchanged.
  const Eigen::VectorXf mean = Eigen::VectorXf::LinSpaced(n, 1.0f, 3.0f),
                        sd = Eigen::VectorXf::Constant(n, 4.0f);
  model.set_feature_statistics(mean, sd);
  AbenBatch<double> moved = batch;
  moved.target = (batch.target * 4.0).colwise() + mean.head(c.target_dim).cast<double>();
  moved.source = (batch.source * 4.0).colwise() + mean.tail(c.source_dim).cast<double>();
  EXPECT_NEAR(model.evaluate(moved).total(), before, 1e-9);
  EXPECT_GT(std::abs(model.evaluate(batch).total() - before), 1e-6);  // and they are used
  EXPECT_THROW(model.set_feature_statistics(mean.head(3), sd.head(3)), std::invalid_argument);
  EXPECT_THROW(model.set_feature_statistics(mean, Eigen::VectorXf::Zero(n)), std::invalid_argument);
  c.standardise_features = false;
  nn::ParamStore<double> plain_store(3);
  Aben<double> plain(c, plain_store);
  EXPECT_THROW(plain.set_feature_statistics(mean, sd), std::invalid_argument);
}

TEST(Aben, GradientsAccumulateAcrossCalls) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<double> store(2);
  Aben<double> model(c, store);
  const auto batch = random_batch<double>(c, kTokens, 4);
  nn::Rng rng(1);
  store.zero_grad();
  model.forward_backward(batch, {}, rng);
  const std::vector<double> once(store.grads(), store.grads() + store.size());
  // A backward that wrote nothing would pass the doubling check below: most entries must move.
  const auto nonzero = std::count_if(once.begin(), once.end(), [](double g) { return std::abs(g) > 1e-12; });
  EXPECT_GT(nonzero, static_cast<std::ptrdiff_t>(once.size() / 2)) << nonzero << " of " << once.size();
  model.forward_backward(batch, {}, rng);
  double max_err = 0, max_once = 0;
  for (nn::Index i = 0; i < store.size(); ++i) {
    const double g = once[static_cast<std::size_t>(i)];
    max_err = std::max(max_err, std::abs(store.grads()[i] - 2 * g));
    max_once = std::max(max_once, std::abs(g));
  }
  EXPECT_GT(max_once, 1e-3);
  EXPECT_LT(max_err, 1e-9 * std::max(1.0, max_once));
}

TEST(Aben, AdamStepsLowerTheLoss) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  const auto batch = random_batch<float>(c, kTokens, 9);
  const double before = model.evaluate(batch).total();
  const auto [first, last] = testing::adam_steps(model, store, batch, 30);
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
  EXPECT_LT(model.evaluate(batch).total(), before);
}

// One double model and one batch of kTokens, shared by the scheduled-sampling tests.
class ScheduledSampling : public ::testing::Test {
 protected:
  const AbenConfig c = tiny_config();
  nn::ParamStore<double> store{3};
  Aben<double> model{c, store};
  const AbenBatch<double> batch = random_batch<double>(c, kTokens, 9);
};

TEST_F(ScheduledSampling, WithTeacherForcingOneIsTeacherForcing) {
  nn::Rng r1(1), r2(77);
  const Losses a = model.loss(batch, step_options(1.0, true), r1);
  const Losses b = model.loss(batch, step_options(1.0, true), r2);
  EXPECT_DOUBLE_EQ(a.total(), b.total());  // no randomness used at epsilon = 1 (dropout 0)
}

TEST_F(ScheduledSampling, WithTeacherForcingZeroFeedsTheModelsOwnArgmax) {
  nn::Rng r1(1), r2(2);
  const Losses tf = model.loss(batch, step_options(1.0, false), r1);
  const Losses ss1 = model.loss(batch, step_options(0.0, false), r1);
  const Losses ss2 = model.loss(batch, step_options(0.0, false), r2);
  // epsilon = 0 is deterministic (always the argmax) and differs from teacher forcing.
  EXPECT_DOUBLE_EQ(ss1.total(), ss2.total());
  EXPECT_NE(ss1.total(), tf.total());
  // Feeding the argmax at every step is greedy decoding: on a batch whose labels ARE the greedy
  // output, epsilon = 0 and teacher forcing see the same inputs, hence the same loss (inference
  // mode, so the columns do not interact through BatchNorm).
  const auto gen = model.generate(batch, {});
  AbenBatch<double> own = batch;
  for (std::size_t i = 0; i < gen.size(); ++i) own.tokens[i] = gen[i].ids;
  nn::Rng r4(4);
  EXPECT_NEAR(model.loss(own, step_options(0.0, false), r4).total(), model.evaluate(own).total(), 1e-12);
  nn::Rng r3(3);
  store.zero_grad();
  const Losses with_grad = model.forward_backward(batch, step_options(0.0, false), r3);
  EXPECT_NEAR(with_grad.total(), ss1.total(), 1e-12);
  EXPECT_GT(store.grad_norm(), 0.0);
}

// A float model of the tiny configuration and a generator, for the tests of inputs and losses.
class TinyFloatModel : public ::testing::Test {
 protected:
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store{3};
  Aben<float> model{c, store};
  nn::Rng rng{1};
};

TEST_F(TinyFloatModel, EmptyBatchAndEmptyTokenLists) {
  const auto empty = random_batch<float>(c, {}, 1, 0);
  const Losses l = model.forward_backward(empty, {}, rng);
  EXPECT_EQ(l.tokens, 0);
  EXPECT_EQ(l.total(), 0.0);
  EXPECT_TRUE(model.generate(empty, {}).empty());
  const auto no_tokens = random_batch<float>(c, {{}, {}}, 1);
  const Losses l2 = model.forward_backward(no_tokens, {}, rng);
  EXPECT_EQ(l2.tokens, 2);  // EOS only
  EXPECT_TRUE(std::isfinite(l2.total()));
  EXPECT_GT(l2.total(), 0.0);
}

TEST_F(TinyFloatModel, BadBatchesThrowNamingTheField) {
  auto batch = random_batch<float>(c, {{5}, {6}}, 1);
  auto bad = batch;
  bad.scene.resize(c.map_channels, 3);
  EXPECT_THROW(
      {
        try {
          model.forward_backward(bad, {}, rng);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("scene"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  bad = batch;
  bad.tokens = {{5}, {99}};
  EXPECT_THROW(model.forward_backward(bad, {}, rng), std::invalid_argument);
  bad.tokens = {{5}, {c.eos_id}};
  EXPECT_THROW(model.forward_backward(bad, {}, rng), std::invalid_argument);
  bad.tokens = {{5}};
  EXPECT_THROW(model.evaluate(bad), std::invalid_argument);
  EXPECT_THROW(model.forward_backward(batch, step_options(1.5, true), rng), std::invalid_argument);
}

TEST_F(TinyFloatModel, SequenceWeightsScaleEachSamplesLoss) {
  auto batch = random_batch<float>(c, kTokens, 2);
  const TrainStepOptions inference = step_options(1.0, false);
  const double plain = model.loss(batch, inference, rng).total();
  batch.weights = {1.0f, 1.0f, 1.0f};
  EXPECT_NEAR(model.loss(batch, inference, rng).total(), plain, 1e-5);
  // Weight 0 on all but one sample: the loss is that sample's token sum over the batch's count.
  double per_sample_sum = 0;
  for (std::size_t i = 0; i < kTokens.size(); ++i) {
    batch.weights.assign(kTokens.size(), 0.0f);
    batch.weights[i] = 1.0f;
    per_sample_sum += model.loss(batch, inference, rng).total();
  }
  EXPECT_NEAR(per_sample_sum, plain, 1e-4);
  batch.weights = {-1.0f, -1.0f, -1.0f};
  EXPECT_NEAR(model.loss(batch, inference, rng).total(), -plain, 1e-5);
  // Branch weights: {0, 0, 1} leaves L_g alone, as self-critical training uses it.
  batch.weights.clear();
  const Losses all = model.loss(batch, inference, rng);
  TrainStepOptions generation_only = inference;
  generation_only.branches = {0.0, 0.0, 1.0};
  const Losses g = model.loss(batch, generation_only, rng);
  EXPECT_EQ(g.visual, 0.0);
  EXPECT_EQ(g.linguistic, 0.0);
  EXPECT_NEAR(g.generation, all.generation, 1e-6);
  generation_only.branches.visual = -1;
  EXPECT_THROW(model.loss(batch, generation_only, rng), std::invalid_argument);
  batch.weights = {1.0f, 2.0f};
  EXPECT_THROW(model.loss(batch, inference, rng), std::invalid_argument);
  batch.weights = {1.0f, std::nanf(""), 1.0f};
  EXPECT_THROW(model.loss(batch, inference, rng), std::invalid_argument);
}

TEST_F(TinyFloatModel, EvaluateLeavesRunningStatisticsAlone) {
  const auto batch = random_batch<float>(c, kTokens, 2);
  const double a = model.evaluate(batch).total();
  model.loss(batch, step_options(1.0, true), rng);
  EXPECT_DOUBLE_EQ(model.evaluate(batch).total(), a);
  model.forward_backward(batch, step_options(1.0, true), rng);  // training mode updates them
  EXPECT_NE(model.evaluate(batch).total(), a);
}

TEST(Aben, SetEmbeddingChecksTheConfiguredLayout) {
  AbenConfig c = tiny_config();
  c.embedding_dim = 9;
  c.freeze_embedding = true;
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  EXPECT_THROW(model.set_embedding(Eigen::MatrixXf::Ones(9, c.vocab_size), false), std::invalid_argument);
  EXPECT_THROW(model.set_embedding(Eigen::MatrixXf::Ones(5, c.vocab_size), true), std::invalid_argument);
  model.set_embedding(Eigen::MatrixXf::Constant(9, c.vocab_size, 0.25f), true);
  EXPECT_FLOAT_EQ(store.find("aben.embedding.weight").value()(3, 4), 0.25f);
  EXPECT_FALSE(store.find("aben.embedding.weight").trainable());
  EXPECT_TRUE(store.contains("aben.embedding.projection.weight"));
  // A frozen table gets no gradient and Adam leaves it alone.
  const auto batch = random_batch<float>(c, kTokens, 2);
  nn::Rng rng(1);
  nn::Adam<float> adam(store);
  store.zero_grad();
  model.forward_backward(batch, {}, rng);
  adam.step();
  EXPECT_FLOAT_EQ(store.find("aben.embedding.weight").value()(3, 4), 0.25f);
}

}  // namespace
}  // namespace aben::model
