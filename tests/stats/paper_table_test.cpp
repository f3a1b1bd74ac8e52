// The paper table from run folders written here: rows in the paper's order, runs by seed,
// mean / std / Welch p-values from the runs, rows without runs kept with a note, the markdown
// beside the paper's numbers, and the compact predictions and references files.
#include "aben/stats/paper_table.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <vector>

#include "aben/stats/stats.hpp"
#include "support/scratch_dir.hpp"

namespace aben::stats {
namespace {

namespace fs = std::filesystem;

// What aben-train --evaluate --scores writes, with every metric at `v` (CIDEr 2v, Referential v/2).
void write_run(const fs::path& results, const std::string& folder, int seed, double v,
               const std::string& meteor = "1.5") {
  const fs::path dir = results / folder / ("seed" + std::to_string(seed));
  fs::create_directories(dir);
  nlohmann::json j = {{"items", 3},      {"Bleu_1", v},
                      {"Bleu_2", v},     {"Bleu_3", v},
                      {"Bleu_4", v},     {"METEOR", v},
                      {"ROUGE_L", v},    {"CIDEr", 2 * v},
                      {"split", "test"}, {"meteor_variant", meteor},
                      {"beam_width", 1}, {"referential", {{"checked", 3}, {"passed", 1}, {"share", v / 2}}}};
  std::ofstream(dir / "scores.json") << j.dump(2);
  std::ofstream(dir / "predictions.jsonl") << "{\"id\":\"a\",\"candidate\":\"x\"}\n";
}

const nlohmann::ordered_json& row(const nlohmann::ordered_json& table, const std::string& name) {
  for (const auto& r : table.at("rows"))
    if (r.at("name") == name) return r;
  throw std::runtime_error("no row " + name);
}

TEST(PaperTable, RowsStatisticsAndPValuesComeFromTheRuns) {
  aben::test::ScratchDir scratch("paper_table");
  const fs::path results = scratch.path() / "results";
  const std::vector<double> tf{0.50, 0.52, 0.55}, ss{0.45, 0.47};
  for (std::size_t i = 0; i < tf.size(); ++i) write_run(results, "aben-tf", static_cast<int>(i + 1), tf[i]);
  for (std::size_t i = 0; i < ss.size(); ++i) write_run(results, "aben-ss", static_cast<int>(i + 1), ss[i]);
  write_run(results, "aben-wo-bbse", 2, 0.4);
  fs::create_directories(results / "aben-wo-bbse" / "seed1");  // unfinished: no scores.json
  fs::create_directories(results / "vse" / "seed1");

  const nlohmann::ordered_json t = build_paper_table({results, "data/sim"});
  EXPECT_EQ(t.at("data"), "data/sim");
  EXPECT_EQ(t.at("split"), "test");
  EXPECT_EQ(t.begin().key(), "data");  // the issue's order: data, split, ..., rows
  EXPECT_EQ(std::next(t.begin()).key(), "split");
  EXPECT_EQ(t.at("meteor"), "1.5");
  EXPECT_TRUE(t.contains("meteor_note"));
  ASSERT_EQ(t.at("rows").size(), 5u);
  const std::vector<std::string> names{"VSE", "Multi-ABN", "ABEN w/o BBSE", "ABEN (SS)", "ABEN (TF)"};
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(t.at("rows")[i].at("name"), names[i]);

  const auto& tf_row = row(t, "ABEN (TF)");
  ASSERT_EQ(tf_row.at("runs").size(), 3u);
  EXPECT_EQ(tf_row.at("runs")[0].at("seed"), 1);
  EXPECT_EQ(tf_row.at("runs")[2].at("predictions"), "results/paper_table/aben-tf/seed3/predictions.jsonl");
  EXPECT_DOUBLE_EQ(tf_row.at("runs")[1].at("scores").at("CIDEr"), 1.04);
  EXPECT_DOUBLE_EQ(tf_row.at("runs")[1].at("scores").at("Referential"), 0.26);
  EXPECT_EQ(tf_row.at("runs")[0].at("scores").size(), kTableMetrics.size());
  EXPECT_NEAR(tf_row.at("mean").at("Bleu_1"), mean(tf), 1e-15);
  EXPECT_NEAR(tf_row.at("std").at("METEOR"), sample_std(tf), 1e-15);
  EXPECT_FALSE(tf_row.contains("p_vs_aben_tf"));

  const auto& ss_row = row(t, "ABEN (SS)");
  EXPECT_NEAR(ss_row.at("p_vs_aben_tf").at("ROUGE_L"), welch_t_test(ss, tf).p, 1e-15);
  EXPECT_EQ(ss_row.at("p_vs_aben_tf").size(), kTableMetrics.size());

  const auto& wo = row(t, "ABEN w/o BBSE");  // one finished run: a mean, no std, no test
  ASSERT_EQ(wo.at("runs").size(), 1u);
  EXPECT_EQ(wo.at("runs")[0].at("seed"), 2);
  EXPECT_TRUE(wo.contains("mean"));
  EXPECT_FALSE(wo.contains("std"));
  EXPECT_FALSE(wo.contains("p_vs_aben_tf"));

  const auto& vse = row(t, "VSE");
  EXPECT_TRUE(vse.at("runs").empty());
  EXPECT_TRUE(vse.contains("note"));

  const std::string md = paper_table_markdown(t);
  EXPECT_NE(md.find("| ABEN (TF) | 3 | 52.3±2.5 / 60.2±1.9 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| VSE | 0 | pending / 43.9±1.5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("METEOR in its 1.5 setting"), std::string::npos);
}

TEST(PaperTable, RunsMustAgreeOnMeteorAndBeTestScores) {
  aben::test::ScratchDir scratch("paper_table");
  write_run(scratch.path(), "aben-tf", 1, 0.5);
  write_run(scratch.path(), "aben-ss", 1, 0.5, "nltk");
  EXPECT_THROW(build_paper_table({scratch.path(), "d"}), std::runtime_error);
  nlohmann::json val = {{"split", "val"}};
  EXPECT_THROW(run_scores_from_json(val, "x"), std::runtime_error);
  nlohmann::json missing = {{"split", "test"}, {"Bleu_1", 0.1}};
  EXPECT_THROW(run_scores_from_json(missing, "x"), std::runtime_error);
}

TEST(PaperTable, CompactPredictionsAndReferences) {
  aben::test::ScratchDir scratch("paper_table");
  const fs::path full = scratch.path() / "full.jsonl";
  std::ofstream(full)
      << R"({"id":"s1","image":"i","candidate":"take the cup","references":["a","b"],"tokens":["take"]})"
      << "\n"
      << R"({"id":"s2","image":"i","candidate":"","references":["c"]})"
      << "\n";
  const fs::path p = scratch.path() / "p.jsonl", r = scratch.path() / "r.jsonl";
  EXPECT_EQ(write_compact_predictions(full, p, r), 2u);
  std::ifstream pi(p), ri(r);
  std::string line;
  std::getline(pi, line);
  EXPECT_EQ(line, R"({"id":"s1","candidate":"take the cup"})");
  std::getline(ri, line);
  EXPECT_EQ(line, R"({"id":"s1","references":["a","b"]})");
  std::ofstream(full) << R"({"id":"s1"})"
                      << "\n";
  EXPECT_THROW(write_compact_predictions(full, p), std::runtime_error);
}

TEST(PaperTable, TheTrivialBaselineSaysTheMostFrequentSentenceEverywhere) {
  EXPECT_EQ(most_frequent_sentence({"b", "a", "c", "a", "b", "a"}), "a");
  EXPECT_EQ(most_frequent_sentence({"pick the cup", "bring the cup", "pick the cup", "bring the cup"}),
            "bring the cup");  // a tie goes to the sentence that sorts first
  EXPECT_THROW(most_frequent_sentence({}), std::invalid_argument);

  aben::test::ScratchDir scratch("paper_table");
  const fs::path refs = scratch.path() / "refs.jsonl",
                 preds = scratch.path() / "trivial" / "predictions.jsonl";
  std::ofstream(refs) << R"({"id":"s1","references":["a"]})"
                      << "\n\n"
                      << R"({"id":"s2","references":["b"]})"
                      << "\n";
  fs::create_directories(preds.parent_path());
  EXPECT_EQ(write_constant_predictions(refs, "bring the cup", preds), 2u);
  std::ifstream in(preds);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, R"({"id":"s1","candidate":"bring the cup"})");
  std::getline(in, line);
  EXPECT_EQ(line, R"({"id":"s2","candidate":"bring the cup"})");
  std::ofstream(refs) << R"({"id":"s1"})"
                      << "\n"
                      << R"({"references":["b"]})"
                      << "\n";
  try {
    write_constant_predictions(refs, "x", preds);
    FAIL() << "a line without an id was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("refs.jsonl:2"), std::string::npos) << e.what();
  }

  // Its aben-eval report enters the table beside the rows.
  nlohmann::json report = {
      {"Bleu_1", 0.3},  {"Bleu_2", 0.2},   {"Bleu_3", 0.1}, {"Bleu_4", 0.05},
      {"METEOR", 0.15}, {"ROUGE_L", 0.25}, {"CIDEr", 0.4},  {"Referential_success", 0.02}};
  std::ofstream(preds.parent_path() / "scores.json") << report.dump();
  write_run(scratch.path() / "results", "aben-tf", 1, 0.5);
  PaperTableOptions options{scratch.path() / "results", "data/sim"};
  options.trivial = preds.parent_path();
  const nlohmann::ordered_json t = build_paper_table(options);
  ASSERT_TRUE(t.contains("trivial"));
  EXPECT_EQ(t.at("trivial").at("candidate"), "bring the cup");
  EXPECT_EQ(t.at("trivial").at("predictions"), "results/paper_table/trivial/predictions.jsonl");
  EXPECT_DOUBLE_EQ(t.at("trivial").at("scores").at("CIDEr"), 0.4);
  EXPECT_DOUBLE_EQ(t.at("trivial").at("scores").at("Referential"), 0.02);
  const std::string md = paper_table_markdown(t);
  EXPECT_NE(
      md.find("| Most frequent training sentence (\"bring the cup\") | – | 30.0 | 20.0 | 10.0 | 5.0 | 25.0 | "
              "15.0 | 40.0 | 2.0 |"),
      std::string::npos)
      << md;
  report.erase("Referential_success");
  EXPECT_THROW(eval_report_scores(report, "scores.json"), std::runtime_error);
}

}  // namespace
}  // namespace aben::stats
