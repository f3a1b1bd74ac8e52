// The paper table's baselines (AbenConfig::architecture multi-abn and vse) beside ABEN: which
// layers each has, that they train and decode through the same Aben<T> calls, and that a model
// file keeps the architecture. Their gradients are checked in aben_test.cpp (WholeModelGradient).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "aben/model/aben.hpp"
#include "test_util.hpp"

namespace aben::model {
namespace {

using testing::random_batch;
using testing::tiny_config;

const std::vector<std::vector<int>> kTokens = {{5, 6, 7, 8, 9}, {10, 5}, {4}};

AbenConfig config_of(const std::string& architecture) {
  AbenConfig c = tiny_config();
  c.architecture = architecture;
  return c;
}

bool has_layer(const nn::ParamStore<float>& store, const std::string& prefix) {
  for (const auto& e : store.entries())
    if (e.name.rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(Baselines, EachArchitectureBuildsItsOwnLayers) {
  struct Expect {
    const char* architecture;
    bool vab, context_lab, latent_lab, generation_mlp;
  };
  for (const Expect& x :
       {Expect{"aben", true, true, false, true}, Expect{"multi-abn", true, false, true, false},
        Expect{"vse", false, false, false, false}}) {
    SCOPED_TRACE(x.architecture);
    nn::ParamStore<float> store(1);
    const Aben<float> model(config_of(x.architecture), store);
    EXPECT_EQ(has_layer(store, "aben.vab.conv1"), x.vab);
    EXPECT_EQ(has_layer(store, "aben.vab.att"), x.vab);
    EXPECT_EQ(has_layer(store, "aben.lab.conv1"), x.context_lab);
    EXPECT_EQ(has_layer(store, "aben.lab.latent_att"), x.latent_lab);
    EXPECT_EQ(has_layer(store, "aben.gen.fc1"), x.generation_mlp);
    EXPECT_TRUE(has_layer(store, "aben.decoder.lstm"));
    EXPECT_TRUE(has_layer(store, "aben.gen.out"));
  }
}

TEST(Baselines, AnUnknownArchitectureIsRejectedByName) {
  AbenConfig c = config_of("show-attend-tell");
  try {
    c.validate();
    FAIL() << "validate() accepted architecture show-attend-tell";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("architecture"), std::string::npos) << e.what();
  }
  // Model files written before the field existed are aben's.
  nlohmann::json j = tiny_config().to_json();
  j.erase("architecture");
  EXPECT_EQ(AbenConfig::from_json(j).architecture, "aben");
  EXPECT_EQ(AbenConfig::from_json(config_of("vse").to_json()).architecture, "vse");
}

class Baseline : public ::testing::TestWithParam<const char*> {};

TEST_P(Baseline, AdamStepsLowerTheLossOfItsBranches) {
  const AbenConfig c = config_of(GetParam());
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  const auto batch = random_batch<float>(c, kTokens, 9);
  const Losses before = model.evaluate(batch);
  const auto [first, last] = testing::adam_steps(model, store, batch, 100);
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
  const Losses after = model.evaluate(batch);
  EXPECT_LT(after.generation, before.generation);
  // vse has one output, no attention branch; multi-abn's visual and linguistic branches learn too.
  if (c.architecture == "vse") {
    EXPECT_EQ(after.visual, 0.0);
    EXPECT_EQ(after.linguistic, 0.0);
  } else {
    EXPECT_LT(after.visual, before.visual);
    EXPECT_LT(after.linguistic, before.linguistic);
  }
}

TEST_P(Baseline, GreedyAndBeamDecodeWithoutAContextAttention) {
  const AbenConfig c = config_of(GetParam());
  nn::ParamStore<float> store(5);
  Aben<float> model(c, store);
  const auto batch = random_batch<float>(c, {}, 4, 3);
  DecodeOptions greedy;
  DecodeOptions forced = greedy;
  forced.force_beam = true;
  const auto g = model.generate(batch, greedy);
  const auto b = model.generate(batch, forced);
  ASSERT_EQ(g.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_EQ(g[i].ids, b[i].ids) << "the beam code at width 1 must be greedy decoding";
    EXPECT_NEAR(g[i].log_prob, b[i].log_prob, 1e-4);
    const auto steps = static_cast<Eigen::Index>(g[i].ids.size() + (g[i].ended ? 1 : 0));
    EXPECT_EQ(g[i].linguistic_attention.size(), 0);
    if (c.architecture == "vse") {
      EXPECT_EQ(g[i].visual_attention.size(), 0);
    } else {
      EXPECT_EQ(g[i].visual_attention.rows(), c.vab_map_h() * c.vab_map_w());
      EXPECT_EQ(g[i].visual_attention.cols(), steps);
    }
  }
  DecodeOptions beam3;
  beam3.beam_width = 3;
  EXPECT_EQ(model.generate(batch, beam3).size(), 3u);
}

TEST_P(Baseline, AModelFileKeepsTheArchitecture) {
  const AbenConfig c = config_of(GetParam());
  nn::ParamStore<float> store(7);
  const Aben<float> model(c, store);
  const auto path = std::filesystem::temp_directory_path() /
                    ("aben_baseline_" + std::string(GetParam()) + "_" + std::to_string(::getpid()) + ".ckpt");
  std::vector<std::string> vocab;
  for (nn::Index i = 0; i < c.vocab_size; ++i) vocab.push_back(std::to_string(i) + "th");
  save_model(path, c, vocab, store);
  const LoadedModel loaded = load_model(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.config.architecture, c.architecture);
  const auto batch = random_batch<float>(c, {}, 4, 2);
  const auto a = model.generate(batch, {}), b = loaded.model->generate(batch, {});
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].ids, b[i].ids);
}

INSTANTIATE_TEST_SUITE_P(Model, Baseline, ::testing::Values("multi-abn", "vse"), [](const auto& test_case) {
  std::string name = test_case.param;
  for (char& ch : name)
    if (ch == '-') ch = '_';
  return name;
});

}  // namespace
}  // namespace aben::model
