#include "aben/train/trainer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "aben/model/aben.hpp"
#include "aben/train/history.hpp"
#include "train_fixture.hpp"

using aben::train::Trainer;
using aben::train::testing::TinyWorld;
namespace fs = std::filesystem;

namespace {

bool same_values(const aben::nn::ParamStore<float>& a, const aben::nn::ParamStore<float>& b) {
  if (a.entries().size() != b.entries().size() || a.size() != b.size()) return false;
  for (aben::nn::Index id = 0; id < static_cast<aben::nn::Index>(a.entries().size()); ++id) {
    const auto va = a.value(id), vb = b.value(id);
    if (a.entry(id).name != b.entry(id).name || va.size() != vb.size()) return false;
    if (std::memcmp(va.data(), vb.data(), sizeof(float) * static_cast<std::size_t>(va.size())) != 0)
      return false;
  }
  return std::memcmp(a.adam_m(), b.adam_m(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0 &&
         std::memcmp(a.adam_v(), b.adam_v(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(Trainer, ScheduleFollowsThePaper) {
  using aben::train::Schedule;
  EXPECT_DOUBLE_EQ(aben::train::teacher_forcing_probability(Schedule::kTeacherForcing, 7, 10), 1.0);
  EXPECT_DOUBLE_EQ(aben::train::teacher_forcing_probability(Schedule::kScheduledSampling, 0, 100), 1.0);
  EXPECT_DOUBLE_EQ(aben::train::teacher_forcing_probability(Schedule::kScheduledSampling, 25, 100), 0.75);
  EXPECT_THROW(aben::train::parse_schedule("sometimes"), std::invalid_argument);
  EXPECT_DOUBLE_EQ(aben::train::learning_rate("constant", 1e-4, 50, 100), 1e-4);
  EXPECT_DOUBLE_EQ(aben::train::learning_rate("cosine", 1e-3, 0, 30), 1e-3);
  EXPECT_NEAR(aben::train::learning_rate("cosine", 1e-3, 15, 30), 1e-3 * (0.02 + 0.49), 1e-12);
  EXPECT_GT(aben::train::learning_rate("cosine", 1e-3, 29, 30), 1e-3 * 0.02);
  EXPECT_THROW(aben::train::learning_rate("step", 1e-3, 0, 30), std::invalid_argument);
}

TEST(Trainer, TablePresetIsThePapersRecipe) {
  // Cross-entropy only, selection by validation METEOR (Section V-B), the cpu preset's budget.
  const auto table = aben::train::preset_training("table");
  EXPECT_EQ(table.self_critical_epochs, 0);
  EXPECT_EQ(table.select, "meteor");
  EXPECT_EQ(table.epochs, 40);
  EXPECT_DOUBLE_EQ(table.lr, 1e-3);
  EXPECT_EQ(table.lr_schedule, "cosine");
  EXPECT_THROW(aben::train::preset_training("huge"), std::invalid_argument);
}

TEST(Trainer, OneEpochLowersTheLossAndWritesLogPlotCheckpoints) {
  TinyWorld w("epoch");
  auto opt = w.options("run");
  opt.epochs = 1;
  Trainer t(w.ds, w.features, opt);
  ASSERT_GT(t.train_pairs().size(), 20u);
  const double before = t.loss_of(t.train_pairs()).total();
  const auto rec = t.run_epoch();
  const double after = t.loss_of(t.train_pairs()).total();
  EXPECT_TRUE(std::isfinite(before));
  EXPECT_LT(after, before * 0.97) << "before " << before << " after " << after;
  EXPECT_GT(rec.train_total(), 0);
  EXPECT_GT(rec.val_total(), 0);
  EXPECT_GE(rec.val_meteor, 0);
  EXPECT_EQ(rec.step, t.step());

  // CSV: header + one row that agrees with the record.
  const auto rows = aben::train::read_csv(opt.out_dir / "train_log.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].epoch, 1);
  EXPECT_NEAR(rows[0].train_generation, rec.train_generation, 1e-6);
  EXPECT_NEAR(rows[0].val_meteor, rec.val_meteor, 1e-6);
  // The plot is a readable PNG.
  const cv::Mat png = cv::imread((opt.out_dir / "loss.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_GT(png.cols, 200);
  // Both checkpoints load; last has the optimiser state and the trainer state.
  const auto last = aben::model::load_model(opt.out_dir / "last.ckpt");
  EXPECT_TRUE(last.has_optimizer_state);
  EXPECT_EQ(last.extra.at("trainer").at("epoch").get<int>(), 1);
  EXPECT_EQ(last.extra.at("backbone_id").get<std::string>(), w.features.backbone_id);
  EXPECT_EQ(last.extra.at("tokenizer").get<std::string>(), "wordpiece");
  const auto best = aben::model::load_model(opt.out_dir / "best.ckpt");
  EXPECT_FALSE(best.has_optimizer_state);
  EXPECT_EQ(best.vocabulary.size(), static_cast<std::size_t>(t.codec().vocab_size()));
  EXPECT_TRUE(fs::exists(opt.out_dir / "vocab.txt"));
}

TEST(Trainer, ResumeContinuesBitExactly) {
  TinyWorld w("resume");
  auto opt = w.options("straight");
  opt.schedule = aben::train::Schedule::kScheduledSampling;  // exercises the sampling coins too
  opt.epochs = 2;
  Trainer straight(w.ds, w.features, opt);
  straight.run();

  auto first = w.options("split");
  first.schedule = opt.schedule;
  first.epochs = 2;
  {
    Trainer t(w.ds, w.features, first);
    t.run_epoch();  // stop after one of two epochs
  }
  auto resumed = w.options("split");
  resumed.resume = resumed.out_dir / "last.ckpt";
  Trainer t2(w.ds, w.features, resumed);
  EXPECT_EQ(t2.epoch(), 1);
  EXPECT_EQ(t2.max_epoch(), 2);
  t2.run();
  EXPECT_EQ(t2.step(), straight.step());
  EXPECT_TRUE(same_values(straight.store(), t2.store())) << "parameters differ after resume";
  ASSERT_EQ(t2.history().size(), 2u);
  EXPECT_DOUBLE_EQ(t2.history()[1].train_total(), straight.history()[1].train_total());
  EXPECT_DOUBLE_EQ(t2.history()[1].val_meteor, straight.history()[1].val_meteor);
  EXPECT_EQ(aben::train::read_csv(resumed.out_dir / "train_log.csv").size(), 2u);
}

TEST(Trainer, NonFiniteLossStopsAndKeepsTheLastGoodCheckpoint) {
  TinyWorld w("nan");
  const auto opt = w.trained_run("run");
  const auto before = aben::model::load_model(opt.out_dir / "last.ckpt");
  auto bad = w.options("run");
  bad.resume = opt.out_dir / "last.ckpt";
  bad.epochs = 3;
  bad.lr = 1e39;  // overflows float: parameters become infinite after the first step
  Trainer t(w.ds, w.features, bad);
  try {
    t.run();
    FAIL() << "expected a TrainingError";
  } catch (const aben::train::TrainingError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
    EXPECT_NE(msg.find("epoch 2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("last.ckpt (epoch 1)"), std::string::npos) << msg;
  }
  const auto after = aben::model::load_model(opt.out_dir / "last.ckpt");
  EXPECT_EQ(after.extra.at("trainer").at("epoch").get<int>(), 1);
  EXPECT_TRUE(same_values(*before.store, *after.store));
  EXPECT_EQ(aben::train::read_csv(opt.out_dir / "train_log.csv").size(), 1u);
}

TEST(Trainer, CorruptedCheckpointGivesAClearError) {
  TinyWorld w("corrupt");
  const auto opt = w.trained_run("run");
  const fs::path ckpt = opt.out_dir / "last.ckpt";
  std::string bytes;
  {
    std::ifstream in(ckpt, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 1000u);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
  const fs::path broken = opt.out_dir / "broken.ckpt";
  {
    std::ofstream out(broken, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  auto res = w.options("again");
  res.resume = broken;
  try {
    Trainer t(w.ds, w.features, res);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.ckpt"), std::string::npos) << e.what();
  }
  // A model without optimiser state cannot be resumed, and says so.
  res.resume = opt.out_dir / "best.ckpt";
  try {
    Trainer t(w.ds, w.features, res);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("optimiser state"), std::string::npos) << e.what();
  }
  // Truncated.
  {
    std::ofstream out(broken, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), 100);
  }
  res.resume = broken;
  EXPECT_THROW(Trainer(w.ds, w.features, res), std::runtime_error);
}

TEST(FeatureStatistics, MeanAndPopulationStdPerRowOverTheGivenSamples) {
  aben::train::FeatureTable t;
  t.target.resize(2, 3);
  t.target << 1, 3, 100,  // row 0 over samples {0, 1}: mean 2, std 1
      5, 5, 100;          // row 1: a constant row gets std 1, never 0
  t.source.resize(1, 3);
  t.source << 0, 4, -7;  // mean 2, std 2
  const auto st = aben::train::feature_statistics(t, {0, 1});
  ASSERT_EQ(st.mean.size(), 3);
  EXPECT_FLOAT_EQ(st.mean(0), 2.0f);
  EXPECT_FLOAT_EQ(st.std(0), 1.0f);
  EXPECT_FLOAT_EQ(st.mean(1), 5.0f);
  EXPECT_FLOAT_EQ(st.std(1), 1.0f);
  EXPECT_FLOAT_EQ(st.mean(2), 2.0f);
  EXPECT_FLOAT_EQ(st.std(2), 2.0f);
  EXPECT_THROW(aben::train::feature_statistics(t, {}), std::invalid_argument);
}

// --neighbourhood: the model reads the target's neighbourhood on the map in x_f, standardised
// with the training split's statistics; training lowers the loss, a resume keeps it, and the
// decoding batches carry the same neighbourhood the training batches did.
TEST(Trainer, TheNeighbourhoodOptionTrainsAndDecodesWithTheMapAroundTheTarget) {
  TinyWorld w("neighbourhood");
  auto opt = w.options("run");
  opt.epochs = 2;
  opt.neighbourhood = 1;
  {
    Trainer t(w.ds, w.features, opt);
    EXPECT_TRUE(t.config().neighbourhood);
    const double before = t.loss_of(t.train_pairs()).total();
    t.run_epoch();
    EXPECT_LT(t.loss_of(t.train_pairs()).total(), before * 0.97);
  }
  auto resumed = w.options("run");
  resumed.resume = resumed.out_dir / "last.ckpt";  // the setting comes back from the checkpoint
  Trainer t2(w.ds, w.features, resumed);
  EXPECT_TRUE(t2.config().neighbourhood);
  t2.run();
  const auto bundle = aben::model::load_model_bundle(opt.out_dir / "best.ckpt");
  EXPECT_TRUE(bundle.config().neighbourhood);
  const aben::train::BatchMaker maker(w.ds, w.features, true);
  const std::size_t sample = 3;
  const auto from_training = maker.samples(std::vector<std::size_t>{sample});
  const auto px = w.features.map.pixels();
  const Eigen::VectorXf target = w.features.target.col(sample), source = w.features.source.col(sample);
  const Eigen::MatrixXf scene =
      w.features.scene.middleCols(static_cast<Eigen::Index>(w.features.scene_index[sample]) * px, px);
  const std::vector<aben::model::DecodeInput> input = {
      {target, source, scene, w.ds.relation_features(w.ds.samples()[sample])}};
  const auto for_decoding = bundle.decode_batch(input);
  ASSERT_EQ(for_decoding.neighbourhood.rows(), 6 * w.features.scene.rows());
  EXPECT_EQ(for_decoding.neighbourhood, from_training.neighbourhood);
  EXPECT_EQ(bundle.network().generate(for_decoding, {}).size(), 1u);
}

TEST(FeatureStatistics, VisualStatisticsCoverTheNeighbourhoodRows) {
  aben::model::AbenBatch<float> b;
  b.target = Eigen::MatrixXf::Constant(1, 2, 3.0f);
  b.source.resize(1, 2);
  b.source << 0, 4;
  b.neighbourhood.resize(1, 2);
  b.neighbourhood << 1, 1;
  const auto st = aben::train::visual_statistics(b);
  ASSERT_EQ(st.mean.size(), 3);
  EXPECT_FLOAT_EQ(st.mean(1), 2.0f);
  EXPECT_FLOAT_EQ(st.std(1), 2.0f);
  EXPECT_FLOAT_EQ(st.std(2), 1.0f);  // constant: 1, never 0
  b.neighbourhood.resize(0, 0);
  EXPECT_EQ(aben::train::visual_statistics(b).mean.size(), 2);
}
