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

msg::RunControl run_marker(const std::string& run, msg::RunControlKind kind, std::uint32_t count) {
  msg::RunControl rc;
  rc.run_id = run;
  rc.kind = kind;
  rc.query_count = count;
  return rc;
}
msg::RunControl end_of(const std::string& run, std::uint32_t n) {
  return run_marker(run, msg::RunControlKind::kEnd, n);
}
msg::RunControl start_of(const std::string& run, std::uint32_t planned) {
  return run_marker(run, msg::RunControlKind::kStart, planned);
}

MetricsOptions fast() {
  MetricsOptions o;
  o.score.threads = 1;
  return o;
}

msg::ComponentStatus heartbeat(const std::string& id, msg::ComponentKind kind = msg::ComponentKind::kDecoder,
                               msg::ComponentState state = msg::ComponentState::kRunning) {
  msg::ComponentStatus s;
  s.kind = kind;
  s.instance_id = id;
  s.state = state;
  return s;
}

// A core that has seen the heartbeats of the decoders "d1" and "d2".
MetricsCore announced_core(MetricsOptions o = fast()) {
  MetricsCore core(std::move(o));
  core.add_worker_status(heartbeat("d1"), 0);
  core.add_worker_status(heartbeat("d2"), 0);
  return core;
}

constexpr std::int64_t kSecond = 1000000000;

TEST(MetricsCore, JoinsInEitherOrderAndScoresEachRequestOnce) {
  MetricsCore core = announced_core();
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
  MetricsCore core = announced_core();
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
  MetricsCore core = announced_core();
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
  MetricsCore core = announced_core();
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

TEST(MetricsCore, InstructionsOfUnannouncedWorkersAreHeldThenRejectedAndNeverTakeTheRequest) {
  MetricsOptions o = fast();
  o.announce_grace_s = 2;
  MetricsCore core = announced_core(o);
  MetricsCore::Outcome out;
  core.add_query(query("r", 0, {"bring me the red cup"}));
  // A forged instruction for the request from a worker id no heartbeat announced: held.
  EXPECT_FALSE(core.add_instruction(instruction("r", 0, "forged words", "intruder#1"), 0, &out));
  EXPECT_EQ(out, MetricsCore::Outcome::kHeld);
  EXPECT_EQ(core.held(), 1u);
  // The honest decoder's instruction is scored: the held one took no place.
  auto honest = core.add_instruction(instruction("r", 0, "bring me the red cup", "d1"), kSecond, &out);
  ASSERT_TRUE(honest);
  EXPECT_EQ(out, MetricsCore::Outcome::kScored);
  EXPECT_EQ(honest->worker_id, "d1");
  core.expire_held(kSecond);  // within the grace period
  EXPECT_EQ(core.held(), 1u);
  core.expire_held(2 * kSecond);
  EXPECT_EQ(core.held(), 0u);
  EXPECT_EQ(core.unannounced_rejected(), 1u);
  const RunState* run = core.run("r");
  EXPECT_EQ(run->unannounced, 1u);
  EXPECT_EQ(run->duplicates, 0u);
  ASSERT_EQ(run->items.size(), 1u);
  EXPECT_EQ(run->items[0].candidate, "bring me the red cup");
  const auto rejections = core.take_rejections();
  ASSERT_EQ(rejections.size(), 1u);
  EXPECT_EQ(rejections[0].reason_class, "unannounced");
  EXPECT_NE(rejections[0].message.find("intruder#1"), std::string::npos);
  EXPECT_EQ(core.pending_bytes(), 0u);
}

TEST(MetricsCore, AnInstructionAheadOfItsDecodersFirstHeartbeatIsScoredWhenTheHeartbeatComes) {
  MetricsCore core(fast());
  MetricsCore::Outcome out;
  core.add_query(query("r", 0, {"bring me the red cup"}));
  EXPECT_FALSE(core.add_instruction(instruction("r", 0, "the red cup", "decoder#7"), 0, &out));
  EXPECT_EQ(out, MetricsCore::Outcome::kHeld);
  // Only a decoder that runs (or idles) announces itself.
  EXPECT_TRUE(core.add_worker_status(heartbeat("decoder#7", msg::ComponentKind::kEncoder), 0).empty());
  EXPECT_TRUE(core.add_worker_status(
                      heartbeat("decoder#7", msg::ComponentKind::kDecoder, msg::ComponentState::kStarting), 0)
                  .empty());
  EXPECT_FALSE(core.announced("decoder#7"));
  const auto released = core.add_worker_status(heartbeat("decoder#7"), 0);
  ASSERT_EQ(released.size(), 1u);
  EXPECT_EQ(released[0].candidate, "the red cup");
  EXPECT_EQ(core.held(), 0u);
  EXPECT_TRUE(core.add_worker_status(
                      heartbeat("decoder#8", msg::ComponentKind::kDecoder, msg::ComponentState::kIdle), 0)
                  .empty());
  EXPECT_TRUE(core.announced("decoder#8"));
}

TEST(MetricsCore, TheHoldForUnannouncedWorkersIsBounded) {
  MetricsOptions o = fast();
  o.max_held = 2;
  MetricsCore core(o);
  MetricsCore::Outcome out;
  for (int k = 0; k < 2; ++k) {
    core.add_instruction(instruction("r", k, "x", "ghost"), 0, &out);
    EXPECT_EQ(out, MetricsCore::Outcome::kHeld);
  }
  core.add_instruction(instruction("r", 2, "x", "ghost"), 0, &out);
  EXPECT_EQ(out, MetricsCore::Outcome::kRejected);
  EXPECT_EQ(core.held(), 2u);
  EXPECT_EQ(core.unannounced_rejected(), 1u);
}

// A run with RUN_START planning `planned`, `queries` queries, `answered` of them answered and
// RUN_END counting `end`.
MetricsCore run_of(std::uint32_t planned, int queries, int answered, std::uint32_t end) {
  MetricsCore core = announced_core();
  core.add_run_control(start_of("r", planned));
  for (int k = 0; k < queries; ++k) core.add_query(query("r", k, {"the cup"}));
  for (int k = 0; k < answered; ++k) core.add_instruction(instruction("r", k, "the cup"), 0);
  core.add_run_control(end_of("r", end));
  return core;
}

TEST(MetricsCore, ARunIsCompleteOnlyWhenPlanCountQueriesAndResultsAgree) {
  {
    const auto core = run_of(4, 4, 4, 4);
    EXPECT_TRUE(core.run("r")->complete());
    EXPECT_TRUE(core.run("r")->incomplete_reasons().empty());
    const auto j = completeness_json(*core.run("r"));
    EXPECT_EQ(j.at("complete"), true);
    EXPECT_EQ(j.at("missing"), 0);
  }
  {  // A RUN_END with a smaller count than planned and seen: final at once, but incomplete.
    const auto core = run_of(4, 4, 4, 3);
    const RunState& r = *core.run("r");
    EXPECT_TRUE(r.all_arrived());
    EXPECT_FALSE(r.complete());
    const auto why = r.incomplete_reasons();
    ASSERT_EQ(why.size(), 2u);
    EXPECT_EQ(why[0], "RUN_END counts 3 queries, RUN_START planned 4");
    EXPECT_EQ(why[1], "RUN_END counts 3 queries, 4 seen");
    EXPECT_TRUE(core.report("r", 0).final_report);  // the MetricReport is final all the same
  }
  {  // A RUN_END counting more queries than were sent: never all arrived; missing ones count.
    const auto core = run_of(0, 4, 4, 6);
    const RunState& r = *core.run("r");
    EXPECT_FALSE(r.all_arrived());
    EXPECT_EQ(r.missing(), 2u);
    const auto j = completeness_json(r);
    EXPECT_EQ(j.at("complete"), false);
    EXPECT_EQ(j.at("missing"), 2);
    EXPECT_EQ(j.at("queries_seen"), 4);
  }
  {  // A query without its instruction.
    const auto core = run_of(4, 4, 3, 4);
    EXPECT_EQ(core.run("r")->missing(), 1u);
    EXPECT_FALSE(core.run("r")->complete());
  }
  {  // Two RUN_ENDs that disagree: wait for the larger, and say so.
    auto core = run_of(4, 4, 4, 2);
    core.add_run_control(end_of("r", 4));
    const RunState& r = *core.run("r");
    EXPECT_EQ(r.expected, 4u);
    ASSERT_FALSE(r.incomplete_reasons().empty());
    EXPECT_EQ(r.incomplete_reasons()[0], "RUN_END markers disagree: 2 4");
  }
}

TEST(MetricsCore, ScoresAndResultsAreInQueryOrderWhateverTheArrivalOrder) {
  const std::vector<std::pair<std::string, std::string>> data = {
      {"bring me the red cup on the shelf", "bring me the red cup"},
      {"take the blue glass next to the teddy bear", "the blue glass near the bear"},
      {"get the small bottle from the wagon", "get me the bottle on the metal wagon"},
      {"fetch the towel", "fetch the white towel on the sofa"},
      {"the green apple on the table", "bring the apple from the table"},
      {"the mug beside the sink", "the mug near the sink please"}};
  auto run = [&](const std::vector<int>& order) {
    MetricsCore core = announced_core();
    for (int k : order) core.add_query(query("r", k, {data[k].first}));
    for (int k : order) core.add_instruction(instruction("r", k, data[k].second, k % 2 ? "d1" : "d2"), 0);
    core.add_run_control(end_of("r", static_cast<std::uint32_t>(order.size())));
    return core;
  };
  const auto forward = run({0, 1, 2, 3, 4, 5});
  const auto shuffled = run({4, 1, 5, 0, 3, 2});
  const auto items = shuffled.items_in_query_order("r");
  ASSERT_EQ(items.size(), 6u);
  for (std::size_t k = 0; k < items.size(); ++k) {
    EXPECT_EQ(items[k].seq, k);
    EXPECT_EQ(items[k].request_id, "r/" + std::to_string(k));
  }
  const auto a = forward.report("r", 0), b = shuffled.report("r", 0);
  EXPECT_EQ(a.bleu, b.bleu);  // to the last bit
  EXPECT_EQ(a.meteor, b.meteor);
  EXPECT_EQ(a.rouge_l, b.rouge_l);
  EXPECT_EQ(a.cider, b.cider);
}

TEST(MetricsCore, OversizedSceneGraphsAreDroppedAndPendingBytesAreCapped) {
  MetricsOptions o = fast();
  o.max_scene_graph_bytes = 1000;
  o.max_pending_bytes_per_run = 20000;
  o.max_pending_bytes = 30000;
  MetricsCore core = announced_core(o);
  auto big = query("r", 0, {"the cup"});
  big.scene_graph_json = std::string(2000, ' ');
  core.add_query(big);
  EXPECT_EQ(core.run("r")->scene_graphs_dropped, 1u);
  EXPECT_LT(core.pending_bytes(), 1000u);
  // At the run's cap, first a query's scene graph, then the query itself is dropped.
  std::size_t fixed = 0;  // the bytes of one query without scene graph
  {
    MetricsCore probe = announced_core();
    probe.add_query(query("p", 1, {"the cup"}));
    fixed = probe.pending_bytes();
  }
  ASSERT_GT(fixed, 0u);
  MetricsOptions tight = fast();
  tight.max_pending_bytes_per_run = 2 * fixed + 500;
  MetricsCore capped = announced_core(tight);
  for (int k = 1; k <= 3; ++k) {
    auto q = query("r", k, {"the cup"});
    q.scene_graph_json = std::string(500, ' ');
    capped.add_query(q);
  }
  const RunState& c = *capped.run("r");
  EXPECT_EQ(c.scene_graphs_dropped, 1u);  // the second query's
  EXPECT_EQ(c.queries_dropped, 1u);       // the third
  EXPECT_EQ(capped.pending_queries(), 2u);
  EXPECT_EQ(capped.pending_bytes(), 2 * fixed + 500);
  // Many queries: the total stays under the cap.
  for (int k = 1; k < 200; ++k) {
    auto q = query("r", k, {"the cup"});
    q.scene_graph_json = std::string(900, ' ');
    core.add_query(q);
    EXPECT_LE(core.pending_bytes(), o.max_pending_bytes_per_run);
  }
  const RunState& r = *core.run("r");
  EXPECT_GT(r.queries_dropped, 0u);
  EXPECT_EQ(core.pending_queries() + r.queries_dropped, 200u);
  // Another run has its own budget up to the total.
  for (int k = 0; k < 50; ++k) core.add_query(query("s", k, {std::string(500, 'x')}));
  EXPECT_LE(core.pending_bytes(), o.max_pending_bytes);
  EXPECT_GT(core.run("s")->queries_dropped, 0u);
  core.add_run_control(end_of("r", 200));
  EXPECT_FALSE(core.run("r")->complete());
  // The final report frees the run's pending queries; what comes later is late.
  const std::size_t before = core.pending_bytes();
  core.mark_final_published("r");
  EXPECT_LT(core.pending_bytes(), before);
  EXPECT_EQ(core.run("r")->pending_bytes, 0u);
  core.add_query(query("r", 300, {"the cup"}));
  core.add_instruction(instruction("r", 1, "the cup"), 0);
  EXPECT_EQ(core.run("r")->late, 2u);
  EXPECT_EQ(core.run("r")->pending_bytes, 0u);
}

TEST(ResultFiles, OnlyPartialFilesUntilTheFinalReportThenAllInQueryOrder) {
  const auto dir = testing::temp_dir("metrics-partial");
  MetricsCore core = announced_core();
  ResultFiles files(dir);
  for (int k : {2, 0, 3, 1}) {  // r/3 without references (a live query): written, not scored
    core.add_query(query("r", k, k == 3 ? std::vector<std::string>{} : std::vector<std::string>{"the cup"}));
    files.append(*core.add_instruction(instruction("r", k, "the cup"), 0));
  }
  const auto run = dir / "r";
  EXPECT_TRUE(std::filesystem::exists(run / "results.jsonl.partial"));
  EXPECT_FALSE(std::filesystem::exists(run / "results.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(run / "report.json"));
  core.add_run_control(end_of("r", 4));
  files.finish("r", core.scores("r"), completeness_json(*core.run("r")));
  for (const char* name : {"results.jsonl", "report.json", "report.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(run / name)) << name;
    EXPECT_FALSE(std::filesystem::exists(run / (std::string(name) + ".partial"))) << name;
  }
  std::ifstream in(run / "results.jsonl");
  std::string line;
  std::vector<std::string> ids;
  while (std::getline(in, line)) ids.push_back(nlohmann::json::parse(line).at("id"));
  EXPECT_EQ(ids, (std::vector<std::string>{"r/0", "r/1", "r/2", "r/3"}));
  const auto report = nlohmann::json::parse(std::ifstream(run / "report.json"));
  EXPECT_EQ(report.at("complete"), true);
  EXPECT_EQ(report.at("scored"), 3);
  EXPECT_TRUE(report.contains("CIDEr"));
}

TEST(MetricsStartup, AMissingWordNetOrAnUnusableOutFailsAtOnceNamingOptionAndPath) {
  auto message = [](const MetricsConfig& c) {
    try {
      check_startup(c);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  MetricsConfig c;
  c.options.score.meteor.wordnet_dir = "/nonexistent";
  const auto wn = message(c);
  EXPECT_EQ(wn.rfind("--wordnet /nonexistent", 0), 0u) << wn;
  EXPECT_EQ(wn.find('\n'), std::string::npos);
  c.options.score.compute_meteor = false;  // no METEOR: no WordNet needed
  EXPECT_EQ(message(c), "");

  const auto dir = testing::temp_dir("metrics-startup");
  std::ofstream(dir / "a-file") << "x";
  c.out_dir = dir / "a-file" / "out";  // cannot be created
  EXPECT_EQ(message(c).rfind("--out " + c.out_dir.string(), 0), 0u) << message(c);
  c.out_dir = "/proc/aben-metrics-out";  // not writable, not even by root
  EXPECT_EQ(message(c).rfind("--out /proc/aben-metrics-out", 0), 0u) << message(c);
  c.out_dir = dir / "new" / "out";  // made when it can be
  EXPECT_EQ(message(c), "");
  EXPECT_TRUE(std::filesystem::is_directory(c.out_dir));
  EXPECT_TRUE(std::filesystem::is_empty(c.out_dir));  // the probe is gone
}

}  // namespace
}  // namespace aben::metrics_component
