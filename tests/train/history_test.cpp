#include "aben/train/history.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "aben/train/loss_plot.hpp"

namespace fs = std::filesystem;
using aben::train::EpochRecord;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aben_train_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<EpochRecord> sample_records(int n) {
  std::vector<EpochRecord> records;
  for (int e = 1; e <= n; ++e) {
    EpochRecord r;
    r.epoch = e;
    r.step = 10 * e;
    r.train_visual = 3.0 / e;
    r.train_linguistic = 2.5 / e + 0.125;
    r.train_generation = 2.0 / e;
    r.val_visual = 3.2 / e + 0.1;
    r.val_linguistic = 2.7 / e;
    r.val_generation = 2.1 / e + 0.2;
    r.val_meteor = 0.1 + 0.01 * e;
    r.val_bleu4 = 0.05 * e;
    r.val_cider = 0.1 * e;
    r.teacher_forcing = 1.0 - 0.1 * e;
    r.seconds = 1.5 * e;
    records.push_back(r);
  }
  return records;
}

}  // namespace

TEST(TrainHistory, CsvRoundTripKeepsEveryColumn) {
  const fs::path dir = temp_dir("csv");
  const auto records = sample_records(5);
  aben::train::write_csv(dir / "log.csv", records);
  const auto back = aben::train::read_csv(dir / "log.csv");
  ASSERT_EQ(back.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(back[i].epoch, records[i].epoch);
    EXPECT_EQ(back[i].step, records[i].step);
    EXPECT_NEAR(back[i].train_linguistic, records[i].train_linguistic, 1e-8);
    EXPECT_NEAR(back[i].val_generation, records[i].val_generation, 1e-8);
    EXPECT_NEAR(back[i].val_meteor, records[i].val_meteor, 1e-8);
    EXPECT_NEAR(back[i].teacher_forcing, records[i].teacher_forcing, 1e-8);
  }
  // The header names the per-branch losses and the metrics.
  std::ifstream in(dir / "log.csv");
  std::string header;
  std::getline(in, header);
  for (const char* col : {"train_visual", "train_linguistic", "train_generation", "val_total", "val_meteor",
                          "val_bleu4", "val_cider", "seconds"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  fs::remove_all(dir);
}

TEST(TrainHistory, JsonRoundTripAndMissingKey) {
  const auto r = sample_records(3)[2];
  const auto j = aben::train::to_json(r);
  const auto back = aben::train::epoch_record_from_json(j);
  EXPECT_EQ(back.epoch, 3);
  EXPECT_DOUBLE_EQ(back.val_cider, r.val_cider);
  auto broken = j;
  broken.erase("val_meteor");
  try {
    (void)aben::train::epoch_record_from_json(broken);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("val_meteor"), std::string::npos) << e.what();
  }
}

TEST(TrainHistory, BadCsvNamesLineAndColumn) {
  const fs::path dir = temp_dir("badcsv");
  aben::train::write_csv(dir / "log.csv", sample_records(2));
  std::string text;
  {
    std::ifstream in(dir / "log.csv");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto pos = text.rfind("\n2,");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos + 1, 1, "two");
  {
    std::ofstream out(dir / "log.csv");
    out << text;
  }
  try {
    (void)aben::train::read_csv(dir / "log.csv");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("epoch"), std::string::npos) << msg;
  }
  EXPECT_THROW((void)aben::train::read_csv(dir / "missing.csv"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(TrainLossPlot, NiceTicksCoverTheRange) {
  const auto t = aben::train::nice_ticks(0.37, 9.2, 6);
  ASSERT_GE(t.size(), 3u);
  EXPECT_LE(t.front(), 0.37 + 2.0);
  EXPECT_GE(t.back(), 9.2 - 2.0);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], t[1] - t[0], 1e-9);
  const double step = t[1] - t[0];
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
              std::abs(mantissa - 5) < 1e-9);
}

TEST(TrainLossPlot, WritesAValidPngWithBothCurves) {
  const fs::path dir = temp_dir("plot");
  aben::train::LossPlotOptions opt;
  opt.width = 640;
  opt.height = 400;
  const auto records = sample_records(12);
  aben::train::save_loss_plot(dir / "loss.png", records, opt);
  const cv::Mat img = cv::imread((dir / "loss.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 400);
  // Both curve colours are present (training: blue-ish, validation: orange).
  int train_px = 0, val_px = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      if (p[0] > 150 && p[2] < 80 && p[1] > 70 && p[1] < 130) ++train_px;
      if (p[2] > 200 && p[0] < 60 && p[1] > 90 && p[1] < 150) ++val_px;
    }
  EXPECT_GT(train_px, 100);
  EXPECT_GT(val_px, 100);
  // Zero and one records still draw.
  EXPECT_NO_THROW((void)aben::train::draw_loss_plot({}, opt));
  EXPECT_NO_THROW((void)aben::train::draw_loss_plot({records[0]}, opt));
  EXPECT_THROW(aben::train::save_loss_plot("/proc/definitely/not/here.png", records, opt), std::exception);
  fs::remove_all(dir);
}

namespace {

// An epoch's record with the validation scores the selection rules read.
EpochRecord scored_epoch(int epoch, double meteor, double referential, double bleu4 = 0, double reward = 0) {
  EpochRecord r;
  r.epoch = epoch;
  r.val_meteor = meteor;
  r.val_referential = referential;
  r.val_bleu4 = bleu4;
  r.train_reward = reward;
  return r;
}

}  // namespace

TEST(TrainHistory, BestEpochFollowsTheSelectionRule) {
  auto rec = [](int epoch, double meteor, double referential, double reward) {
    return scored_epoch(epoch, meteor, referential, 0, reward);
  };
  const std::vector<EpochRecord> h = {rec(1, 0.30, 0.40, 0), rec(2, 0.41, 0.45, 0), rec(3, 0.39, 0.60, 0.7),
                                      rec(4, 0.40, 0.60, 0.8), rec(5, 0.41, 0.55, 0.8)};
  EXPECT_EQ(aben::train::best_epoch(h, "meteor"), 2) << "the first of the METEOR ties";
  EXPECT_EQ(aben::train::best_epoch(h, "referential"), 4) << "referential tie broken by METEOR";
  EXPECT_EQ(aben::train::best_epoch({}, "meteor"), 0);
  EXPECT_THROW(aben::train::best_epoch(h, "cider"), std::invalid_argument);
  EXPECT_EQ(aben::train::first_self_critical_epoch(h), 3);
  EXPECT_EQ(aben::train::first_self_critical_epoch({h[0], h[1]}), 0);
}

TEST(TrainHistory, BestEpochKeepsToTheFloorsWhileAnEpochClearsThem) {
  auto rec = [](int epoch, double meteor, double bleu4, double referential) {
    return scored_epoch(epoch, meteor, referential, bleu4);
  };
  const aben::train::SelectionFloors floors{0.35, 0.45};
  std::vector<EpochRecord> h = {rec(1, 0.34, 0.60, 0.50)};
  EXPECT_EQ(aben::train::best_epoch(h, "referential", floors), 1) << "none clears the floors: the rule alone";
  h.push_back(rec(2, 0.40, 0.62, 0.55));
  EXPECT_EQ(aben::train::best_epoch(h, "referential", floors), 2);
  h.push_back(rec(3, 0.33, 0.43, 0.82));  // picks out more targets, but words them unlike the references
  h.push_back(rec(4, 0.36, 0.44, 0.81));  // METEOR clears, BLEU-4 does not
  h.push_back(rec(5, 0.36, 0.46, 0.80));
  EXPECT_EQ(aben::train::best_epoch(h, "referential", floors), 5);
  EXPECT_EQ(aben::train::best_epoch(h, "referential"), 3) << "no floors";
  EXPECT_EQ(aben::train::best_epoch(h, "meteor", floors), 2);
}
