#include "metrics/metrics_component.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aben/data/dataset.hpp"
#include "aben/metrics/caption_io.hpp"
#include "aben/metrics/report.hpp"
#include "capture/capture.hpp"
#include "fixtures.hpp"

namespace aben::metrics_component {
namespace {

msg::FetchQuery query(const std::string& run, int seq, std::vector<std::string> refs) {
  msg::FetchQuery q;
  q.request_id = run + "/" + std::to_string(seq);
  q.run_id = run;
  q.seq = static_cast<std::uint64_t>(seq);
  q.sample_id = "s" + std::to_string(seq);
  q.image = cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  q.target = {1, 1, 2, 2};
  q.source = {0, 0, 8, 8};
  q.references = std::move(refs);
  return q;
}

msg::Instruction instruction(const std::string& run, int seq, const std::string& text,
                             const std::string& worker = "d1") {
  msg::Instruction i;
  i.request_id = run + "/" + std::to_string(seq);
  i.run_id = run;
  i.seq = static_cast<std::uint64_t>(seq);
  i.text = text;
  i.worker_id = worker;
  i.model_id = "m";
  return i;
}

msg::RunControl end_of(const std::string& run, std::uint32_t n) {
  msg::RunControl rc;
  rc.run_id = run;
  rc.kind = msg::RunControlKind::kEnd;
  rc.query_count = n;
  return rc;
}

MetricsOptions fast() {
  MetricsOptions o;
  o.score.threads = 1;
  return o;
}

TEST(MetricsCore, JoinsInEitherOrderAndScoresEachRequestOnce) {
  MetricsCore core(fast());
  MetricsCore::Outcome out;
  EXPECT_TRUE(core.add_query(query("r", 0, {"bring me the red cup"})).empty());
  auto a = core.add_instruction(instruction("r", 0, "bring me the red cup"), 0, &out);
  ASSERT_TRUE(a);
  EXPECT_EQ(out, MetricsCore::Outcome::kScored);
  EXPECT_EQ(a->references, std::vector<std::string>{"bring me the red cup"});
  // Instruction before its query: waits, then joins.
  EXPECT_FALSE(core.add_instruction(instruction("r", 1, "the blue glass"), 0, &out));
  EXPECT_EQ(out, MetricsCore::Outcome::kWaiting);
  EXPECT_EQ(core.waiting(), 1u);
  const auto joined = core.add_query(query("r", 1, {"take the blue glass"}));
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_EQ(joined[0].candidate, "the blue glass");
  // A second instruction for request 0 (a redone request): dropped.
  EXPECT_FALSE(core.add_instruction(instruction("r", 0, "something else", "d2"), 0, &out));
  EXPECT_EQ(out, MetricsCore::Outcome::kDuplicate);
  const RunState* run = core.run("r");
  ASSERT_NE(run, nullptr);
  EXPECT_EQ(run->items.size(), 2u);
  EXPECT_EQ(run->duplicates, 1u);
  EXPECT_FALSE(run->complete());
  core.add_run_control(end_of("r", 2));
  EXPECT_TRUE(core.run("r")->complete());
  const auto rep = core.report("r", 5);
  EXPECT_TRUE(rep.final_report);
  EXPECT_EQ(rep.sample_count, 2u);
  EXPECT_EQ(rep.expected_count, 2u);
  EXPECT_FALSE(rep.referential_success.has_value());
  msg::validate(rep);
}

TEST(MetricsCore, ReportEqualsScoreCorpusAndTheJsonlReadsBackAsAbenEvalDoes) {
  MetricsCore core(fast());
  const std::vector<std::pair<std::string, std::string>> data = {
      {"bring me the red cup on the shelf", "bring me the red cup"},
      {"take the blue glass next to the teddy bear", "the blue glass near the bear"},
      {"get the small bottle from the wagon", "get me the bottle on the metal wagon"},
      {"fetch the towel", "fetch the white towel on the sofa"}};
  std::vector<metrics::CaptionItem> expected;
  std::ostringstream jsonl;
  for (int i = 0; i < 4; ++i) {
    core.add_query(query("r", i, {data[i].first, data[i].first + " please"}));
    auto item = core.add_instruction(instruction("r", i, data[i].second), 0);
    ASSERT_TRUE(item);
    jsonl << item->to_json().dump() << "\n";
    expected.push_back({item->request_id, data[i].second, {data[i].first, data[i].first + " please"}});
  }
  core.add_run_control(end_of("r", 4));
  auto opt = fast().score;
  const auto want = metrics::score_corpus(expected, opt);
  const auto rep = core.report("r", 0);
  EXPECT_EQ(rep.bleu, want.bleu);
  EXPECT_EQ(rep.meteor, want.meteor);
  EXPECT_EQ(rep.rouge_l, want.rouge_l);
  EXPECT_EQ(rep.cider, want.cider);
  EXPECT_GT(rep.bleu[0], 0.0);

  // The results file is both the predictions and the references of aben-eval.
  const auto dir = testing::temp_dir("metrics-jsonl");
  const auto path = (dir / "results.jsonl").string();
  std::ofstream(path) << jsonl.str();
  const auto items =
      metrics::join_predictions(metrics::read_predictions(path), metrics::read_references(path), path);
  const auto again = metrics::score_corpus(items, opt);
  EXPECT_EQ(again.bleu, want.bleu);
  EXPECT_EQ(again.cider, want.cider);
  EXPECT_EQ(again.meteor, want.meteor);

  write_reports(dir, core.scores("r"));
  std::ifstream rj(dir / "report.json");
  const auto j = nlohmann::json::parse(rj);
  EXPECT_DOUBLE_EQ(j.at("CIDEr").get<double>(), want.cider);
  EXPECT_TRUE(std::filesystem::exists(dir / "report.csv"));
}

TEST(MetricsCore, QueriesWithoutReferencesAreJoinedButNotScored) {
  MetricsCore core(fast());
  core.add_query(query("live", 0, {}));
  MetricsCore::Outcome out;
  auto item = core.add_instruction(instruction("live", 0, "the cup"), 0, &out);
  ASSERT_TRUE(item);
  EXPECT_EQ(out, MetricsCore::Outcome::kUnscored);
  core.add_run_control(end_of("live", 1));
  EXPECT_TRUE(core.run("live")->complete());
  EXPECT_EQ(core.report("live", 0).sample_count, 0u);
}

TEST(MetricsCore, ReferentialSuccessFromTheQuerysSceneGraph) {
  const auto& dir = testing::tiny_dataset();
  auto src = capture::make_dataset_source(dir, "train", 6);
  MetricsCore core(fast());
  int seq = 0, n = 0;
  while (auto it = src->next()) {
    const auto q = capture::make_query(*it, "ref", static_cast<std::uint64_t>(seq), 0);
    EXPECT_GE(find_target_object(q.scene_graph_json, q.target), 0);
    core.add_query(q);
    // Its own first reference passes the check by construction of the data set; a
    // sentence about nothing does not.
    const std::string text = seq % 2 == 0 ? q.references.front() : "bring me it";
    auto item = core.add_instruction(instruction("ref", seq, text), 0);
    ASSERT_TRUE(item);
    ASSERT_TRUE(item->referential.has_value()) << item->referential_reason;
    EXPECT_EQ(*item->referential, seq % 2 == 0) << text << ": " << item->referential_reason;
    ++seq;
    ++n;
  }
  core.add_run_control(end_of("ref", static_cast<std::uint32_t>(n)));
  const auto rep = core.report("ref", 0);
  ASSERT_TRUE(rep.referential_success.has_value());
  EXPECT_DOUBLE_EQ(*rep.referential_success, static_cast<double>((n + 1) / 2) / n);
  EXPECT_THROW(find_target_object("{not json", {0, 0, 1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace aben::metrics_component
