#include "aben/train/listener_training.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "aben/nn/rng.hpp"
#include "support/child_process.hpp"
#include "train_fixture.hpp"

using aben::train::testing::TinyWorld;
namespace fs = std::filesystem;
namespace tr = aben::train;
namespace md = aben::model;

namespace {

md::ListenerConfig synthetic_config() {
  md::ListenerConfig c;
  c.target_dim = 2;
  c.source_dim = 1;
  c.map_channels = 1;
  c.map_h = 1;
  c.map_w = 1;
  c.hash_dim = 8;
  c.hidden = 16;
  c.hidden2 = 8;
  return c;
}

// Targets of 4 candidates each, one of which passes: the one whose sentence bit (1 or 2)
// agrees with the sign of the target's first feature. The passing one sits anywhere in the beam,
// so the beam's best passes a quarter of the time; the rule needs the scene and the sentence.
tr::ListenerExamples synthetic_examples(int targets, std::uint64_t seed) {
  const auto c = synthetic_config();
  aben::nn::Rng rng(seed);
  tr::ListenerExamples ex;
  ex.scene_parts.resize(c.scene_dim(), targets * 4);
  ex.group_begin.push_back(0);
  for (int t = 0; t < targets; ++t) {
    const float f = static_cast<float>(rng.normal());
    const int right = f > 0 ? 1 : 2, wrong = f > 0 ? 2 : 1;
    const auto pass_at = static_cast<int>(rng.below(4));
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXf part = Eigen::VectorXf::Zero(c.scene_dim());
      part(0) = f;
      part(1) = static_cast<float>(rng.normal());
      ex.scene_parts.col(static_cast<aben::nn::Index>(ex.size())) = part;
      ex.hashes.push_back({k == pass_at ? right : wrong, 4 + k});
      ex.labels.push_back(k == pass_at ? 1.0f : 0.0f);
      ex.log_probs.push_back(-static_cast<double>(k));
    }
    ex.group_begin.push_back(ex.size());
  }
  return ex;
}

}  // namespace

TEST(ListenerTraining, LearnsWhichCandidatePassesFromSceneAndSentence) {
  const auto train = synthetic_examples(300, 1), val = synthetic_examples(100, 2);
  md::Listener listener(synthetic_config(), 3);
  tr::ListenerTrainOptions o;
  o.epochs = 40;
  o.batch_size = 32;
  o.lr = 3e-3;
  const auto report = tr::train_listener(listener, train, val, o);
  ASSERT_EQ(report.epochs.size(), 40u);
  EXPECT_LT(report.epochs.back().train_loss, report.epochs.front().train_loss * 0.5);
  EXPECT_NEAR(report.val.oracle, 1.0, 1e-12);
  EXPECT_LT(report.val.beam_best, 0.4);
  EXPECT_GT(report.val.listener, 0.9);
  EXPECT_GE(report.best_epoch, 1);
  // The kept parameters are the best epoch's: they rerank validation as the report says.
  EXPECT_DOUBLE_EQ(tr::rerank_shares(listener, val, listener.config().log_prob_weight).listener,
                   report.val.listener);
  EXPECT_THROW(tr::train_listener(listener, train, tr::ListenerExamples{}, o), std::invalid_argument);
}

TEST(ListenerTraining, AppendKeepsTheGroups) {
  auto a = synthetic_examples(3, 1);
  const auto b = synthetic_examples(2, 2);
  a.append(b);
  EXPECT_EQ(a.size(), 20u);
  EXPECT_EQ(a.targets(), 5u);
  EXPECT_EQ(a.group_begin, (std::vector<std::size_t>{0, 4, 8, 12, 16, 20}));
  EXPECT_EQ(a.scene_parts.cols(), 20);
  EXPECT_EQ(a.scene_parts.col(12), b.scene_parts.col(0));
}

// A real decoder on the tiny simulated world: its beam candidates, the oracle reranker, a
// listener trained by aben-listener-train's command, and --rerank listener in --evaluate.
TEST(ListenerTraining, TrainsOnADecodersCandidatesAndReranksTheEvaluation) {
  TinyWorld w("listener", 12);
  const auto opt = w.trained_run("run", 2);
  const fs::path model_path = opt.out_dir / "best.ckpt";
  const auto model = aben::model::load_model_bundle(model_path);
  std::vector<std::size_t> samples;
  for (std::size_t i = 0; i < w.ds.samples().size(); ++i) samples.push_back(i);
  tr::DecodeRun run;
  run.decode.beam_width = 4;
  const auto candidates = tr::decode_candidates(model, w.ds, w.features, samples, run);
  const auto best = tr::decode_samples(model, w.ds, w.features, samples, run);
  ASSERT_EQ(candidates.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_FALSE(candidates[i].empty());
    EXPECT_LE(candidates[i].size(), 4u);
    EXPECT_EQ(candidates[i].front().text, best[i].text);  // front() is the beam's sentence
    for (std::size_t k = 1; k < candidates[i].size(); ++k)
      if (candidates[i][k].generation.ended == candidates[i][k - 1].generation.ended) {
        EXPECT_LE(candidates[i][k].generation.log_prob, candidates[i][k - 1].generation.log_prob);
      }
  }
  // Drawn candidates come after the beam's, each a sentence the list did not have yet.
  tr::DecodeRun drawn = run;
  drawn.sampled_candidates = 6;
  drawn.sample_temperature = 1.5;
  const auto wider = tr::decode_candidates(model, w.ds, w.features, samples, drawn);
  std::size_t added = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_GE(wider[i].size(), candidates[i].size());
    EXPECT_LE(wider[i].size(), candidates[i].size() + 6);
    for (std::size_t k = 0; k < candidates[i].size(); ++k) EXPECT_EQ(wider[i][k].text, candidates[i][k].text);
    for (std::size_t a = 0; a < wider[i].size(); ++a)
      for (std::size_t b = a + 1; b < wider[i].size(); ++b)
        EXPECT_NE(wider[i][a].generation.ids, wider[i][b].generation.ids);
    added += wider[i].size() - candidates[i].size();
  }
  EXPECT_GT(added, 0u);
  // The oracle never loses to the beam's best.
  auto best_copy = best;
  auto oracle = tr::pick_first_passing(w.ds, candidates);
  const auto plain = tr::evaluate_predictions(w.ds, best_copy);
  const auto checked = tr::evaluate_predictions(w.ds, oracle);
  EXPECT_GE(checked.referential_passed, plain.referential_passed);
  std::size_t outcomes = 0;
  for (const auto& [name, n] : plain.outcomes) outcomes += n;
  EXPECT_EQ(outcomes, plain.referential_checked);
  EXPECT_EQ(plain.outcomes.count("unique") ? plain.outcomes.at("unique") : 0u, plain.referential_passed);

  tr::ListenerTrainCommand lc;
  lc.decoder = model_path;
  lc.train_data = {w.data_dir};
  lc.val_data = w.data_dir;
  lc.backbone.path = w.backbone;
  lc.out = w.root / "listener.ckpt";
  lc.beam_width = 4;
  lc.config.hash_dim = 64;
  lc.config.hidden = 8;
  lc.config.hidden2 = 4;
  lc.options.epochs = 3;
  const auto report = tr::run_listener_train_command(lc);
  EXPECT_EQ(report.epochs.size(), 3u);
  ASSERT_TRUE(fs::exists(lc.out));
  const auto written = nlohmann::json::parse(std::ifstream(lc.out.string() + ".json"));
  EXPECT_EQ(written.at("decoder"), model.id);
  EXPECT_GE(report.val.oracle, report.val.listener);

  tr::EvaluateCommand c;
  c.model = model_path;
  c.data_dir = w.data_dir;
  c.features.backbone.path = w.backbone;
  c.features.cache = w.root / "features.bin";
  c.split = std::nullopt;
  c.progress = false;
  c.decode.beam_width = 4;
  c.rerank = "listener";
  EXPECT_THROW(tr::run_evaluate_command(c), std::invalid_argument);  // no --listener
  c.listener = lc.out;
  const auto r = tr::run_evaluate_command(c);
  EXPECT_EQ(r.scores_json.at("rerank"), "listener");
  EXPECT_EQ(r.report.scores.n_items, w.ds.samples().size());
  c.rerank = "check";
  EXPECT_THROW(tr::run_evaluate_command(c), std::invalid_argument);  // a listener without its rerank
  c.listener.clear();
  const auto o = tr::run_evaluate_command(c);
  EXPECT_EQ(o.report.referential_passed, checked.referential_passed);
  c.rerank = "best";
  EXPECT_THROW(tr::run_evaluate_command(c), std::invalid_argument);
}

// The real aben-listener-train: trains on the tiny world, and a decoder file that is not a model
// ends it with exit 1 and a message naming the file.
TEST(ListenerTraining, BinaryTrainsAndNamesABadDecoderFile) {
  TinyWorld w("listener_cli", 8);
  const auto opt = w.trained_run("run", 1);
  const std::string bin = std::string(ABEN_BIN_DIR) + "/aben-listener-train";
  const fs::path out = w.root / "l.ckpt";
  aben::test::Child ok({bin,
                        "--decoder",
                        (opt.out_dir / "best.ckpt").string(),
                        "--train-data",
                        w.data_dir.string(),
                        "--val-data",
                        w.data_dir.string(),
                        "--backbone",
                        w.backbone.string(),
                        "--out",
                        out.string(),
                        "--beam",
                        "3",
                        "--epochs",
                        "2",
                        "--hidden",
                        "8",
                        "--hash-dim",
                        "64",
                        "--no-progress"},
                       (w.root / "ok").string());
  ASSERT_EQ(ok.wait_for(std::chrono::seconds(120)), 0) << ok.err();
  EXPECT_EQ(nlohmann::json::parse(ok.out()).at("epochs").size(), 2u) << ok.out();
  EXPECT_NO_THROW(aben::model::Listener::load(out));

  aben::test::Child bad(
      {bin, "--decoder", w.backbone.string(), "--train-data", w.data_dir.string(), "--val-data",
       w.data_dir.string(), "--backbone", w.backbone.string(), "--out", (w.root / "m.ckpt").string()},
      (w.root / "bad").string());
  ASSERT_EQ(bad.wait_for(std::chrono::seconds(120)), 1);
  EXPECT_NE(bad.err().find(w.backbone.string()), std::string::npos) << bad.err();
  EXPECT_FALSE(fs::exists(w.root / "m.ckpt"));
}
