#include "aben/train/evaluate.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "aben/train/trainer.hpp"
#include "train_fixture.hpp"

using aben::train::testing::TinyWorld;
namespace fs = std::filesystem;

TEST(Evaluate, DecodesASplitAndWritesPredictionsAndScores) {
  TinyWorld w("evaluate");
  const auto opt = w.trained_run("run");
  aben::train::EvaluateCommand c;
  c.model = opt.out_dir / "best.ckpt";
  c.data_dir = w.data_dir;
  c.features.backbone.path = w.backbone;
  c.features.cache = w.root / "features.bin";
  c.split = aben::data::Split::kTest;
  c.progress = false;
  c.predictions = w.root / "out" / "predictions.jsonl";
  c.scores = w.root / "out" / "scores.json";
  // A missing folder is an error naming the option and the path, found before the decode; it
  // is not made.
  try {
    aben::train::run_evaluate_command(c);
    ADD_FAILURE() << "a missing --predictions folder was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--predictions " + c.predictions.string()), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(w.root / "out"));
  fs::create_directories(w.root / "out");
  const auto r = aben::train::run_evaluate_command(c);
  EXPECT_EQ(r.predictions, c.predictions);
  EXPECT_EQ(r.scores, c.scores);
  const auto test = aben::train::split_samples(w.ds, aben::data::Split::kTest);
  ASSERT_FALSE(test.empty());
  EXPECT_EQ(r.report.scores.n_items, test.size());
  EXPECT_EQ(r.report.referential_checked, test.size());  // simulated images carry scene graphs
  for (double b : r.report.scores.bleu) {
    EXPECT_GE(b, 0.0);
    EXPECT_LE(b, 1.0);
  }
  // One JSON line per test sample with the candidate and the references.
  std::ifstream in(r.predictions);
  std::string line;
  std::size_t lines = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j.contains("candidate"));
    EXPECT_FALSE(j.at("references").empty());
    EXPECT_TRUE(j.at("referential").is_boolean());
    ++lines;
  }
  EXPECT_EQ(lines, test.size());
  const auto scores = nlohmann::json::parse(std::ifstream(r.scores));
  EXPECT_TRUE(scores.contains("METEOR"));
  EXPECT_TRUE(scores.at("distinct").contains("pair_share"));
  EXPECT_EQ(scores, r.scores_json);

  // Without --predictions and --scores nothing is written anywhere (the scores are returned).
  aben::train::EvaluateCommand quiet = c;
  quiet.predictions.clear();
  quiet.scores.clear();
  const auto before =
      std::distance(fs::recursive_directory_iterator(w.root), fs::recursive_directory_iterator{});
  const auto q = aben::train::run_evaluate_command(quiet);
  EXPECT_TRUE(q.predictions.empty());
  EXPECT_TRUE(q.scores.empty());
  EXPECT_TRUE(q.scores_json.contains("METEOR"));
  EXPECT_EQ(std::distance(fs::recursive_directory_iterator(w.root), fs::recursive_directory_iterator{}),
            before);
  EXPECT_FALSE(fs::exists(c.model.parent_path() / "best_test_scores.json"));

  // --decode-batch (aben-decoder's --batch): the sentences do not depend on the batch size, nor
  // on which samples share a batch (docs/performance.md, "Dynamic batching").
  auto candidates = [](const fs::path& jsonl) {
    std::map<std::string, std::string> out;
    std::ifstream f(jsonl);
    for (std::string l; std::getline(f, l);) {
      const auto j = nlohmann::json::parse(l);
      out[j.at("id").get<std::string>()] = j.at("candidate").get<std::string>();
    }
    return out;
  };
  const auto batch64 = candidates(c.predictions);
  for (int bs : {1, 2}) {
    aben::train::EvaluateCommand small = c;
    small.batch_size = bs;
    small.predictions = w.root / "out" / ("predictions_b" + std::to_string(bs) + ".jsonl");
    small.scores.clear();
    (void)aben::train::run_evaluate_command(small);
    EXPECT_EQ(candidates(small.predictions), batch64) << "--decode-batch " << bs;
  }

  // --split all scores every sample of the data set; --precision bf16 decodes from bf16 weights
  // and says so in the scores.
  aben::train::EvaluateCommand all = c;
  all.split = std::nullopt;
  all.precision = "bf16";
  all.predictions = w.root / "out" / "predictions_all.jsonl";
  all.scores.clear();
  const auto every = aben::train::run_evaluate_command(all);
  EXPECT_EQ(every.report.scores.n_items, w.ds.samples().size());
  EXPECT_EQ(every.scores_json.at("split"), "all");
  EXPECT_EQ(every.scores_json.at("decode_precision"), "bf16");
  EXPECT_EQ(candidates(all.predictions).size(), w.ds.samples().size());
  EXPECT_EQ(r.scores_json.at("decode_precision"), "fp32");
  all.precision = "fp16";
  EXPECT_THROW(aben::train::run_evaluate_command(all), std::invalid_argument);

  // A model evaluated with another backbone's features is refused.
  aben::train::EvaluateCommand other = c;
  aben::vision::NativeCnnConfig cnn;
  cnn.stem_channels = 4;
  cnn.blocks = {{8, 2}, {8, 2}};
  cnn.scene_size = 32;
  cnn.crop_size = 16;
  aben::vision::CropClassifier different(cnn, w.ds.object_kinds(), w.ds.colours(),
                                         aben::vision::Normalization::centred(), 99);
  other.features.backbone.path = w.root / "other.ckpt";
  other.features.cache = w.root / "other_features.bin";
  different.save(other.features.backbone.path);
  EXPECT_THROW(aben::train::run_evaluate_command(other), std::runtime_error);
}

TEST(Evaluate, DistinctSentencesCountsTargetsOfTheSameImage) {
  TinyWorld w("distinct", 6);
  std::vector<aben::train::Prediction> preds;
  std::map<std::size_t, int> per_image;
  for (std::size_t i = 0; i < w.ds.samples().size(); ++i) {
    aben::train::Prediction p;
    p.sample = i;
    const auto img = w.ds.samples()[i].image_index;
    // The first two targets of each image get the same sentence, later ones differ.
    const int k = per_image[img]++;
    p.text = k < 2 ? "same" : "other " + std::to_string(k);
    preds.push_back(p);
  }
  const auto st = aben::train::distinct_sentences(w.ds, preds);
  std::size_t images = 0, pairs = 0, same = 0;
  for (const auto& [img, n] : per_image)
    if (n >= 2) {
      ++images;
      pairs += static_cast<std::size_t>(n * (n - 1) / 2);
      ++same;
    }
  EXPECT_EQ(st.images, images);
  EXPECT_EQ(st.pairs, pairs);
  EXPECT_EQ(st.pairs_distinct, pairs - same);
  EXPECT_EQ(st.images_distinct, 0u);
}

TEST(Viz, WritesAPngOfTheExpectedSize) {
  TinyWorld w("viz");
  const auto opt = w.trained_run("run");
  const auto test = aben::train::split_samples(w.ds, aben::data::Split::kTest);
  ASSERT_FALSE(test.empty());
  const fs::path out = w.root / "viz.png";
  const std::string cmd = std::string(ABEN_BIN_DIR) + "/aben-viz --model " +
                          (opt.out_dir / "best.ckpt").string() + " --data " + w.data_dir.string() +
                          " --backbone " + w.backbone.string() + " --features " +
                          (w.root / "features.bin").string() + " --sample " + w.ds.samples()[test[0]].id +
                          " --width 1000 --height 760 --out " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const cv::Mat img = cv::imread(out.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1000);
  EXPECT_EQ(img.rows, 760);
  // An unknown sample is a clear error (non-zero exit).
  const std::string bad = std::string(ABEN_BIN_DIR) + "/aben-viz --model " +
                          (opt.out_dir / "best.ckpt").string() + " --data " + w.data_dir.string() +
                          " --backbone " + w.backbone.string() + " --sample no_such_sample --out " +
                          out.string() + " 2>/dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
}
