// Integrity without DDS Security (issue #19, docs/reliability.md), with the real processes:
// forged instructions from a worker no heartbeat announced are not scored and the honest
// report equals a clean run's; a forged RUN_END with a wrong count gives a final report
// marked incomplete and a non-zero exit of aben-metrics; queries with 10 MB scene graphs
// leave aben-metrics far under 256 MiB.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "aben/dds/dds.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

constexpr int kExitIncomplete = 3;  // aben-metrics' metrics_component::kExitIncomplete

nlohmann::json report_of(const std::filesystem::path& run_dir) {
  std::ifstream in(run_dir / "report.json");
  return nlohmann::json::parse(in);
}

// Instructions for the request ids <run>/0 .. <run>/n-1 from a worker id that no heartbeat
// announced, written and acknowledged.
void forge_instructions(const std::string& partition, const std::string& run, int n) {
  dds::Participant p;
  dds::Topic<msg::Instruction> topic(p);
  dds::Writer<msg::Instruction> forged(p, topic, dds::writer_qos(dds::topics::kInstruction), {partition});
  ASSERT_TRUE(forged.wait_for_readers(1, 60s));
  for (int k = 0; k < n; ++k) {
    msg::Instruction i;
    i.request_id = run + "/" + std::to_string(k);
    i.run_id = run;
    i.seq = static_cast<std::uint64_t>(k);
    i.text = "forged words of an intruder";
    i.worker_id = "intruder#1";
    i.model_id = "forged";
    forged.write(i);
  }
  ASSERT_TRUE(forged.wait_for_acks(30s));
}

TEST_F(PipelineTest, ForgedInstructionsOfAnUnannouncedWorkerAreNotScoredAndTheReportEqualsACleanRuns) {
  Child& metrics = start("aben-metrics",
                         {"--out", (dir_ / "metrics").string(), "--runs", "2", "--threads", "1", "--instance",
                          "metrics#1", "--announce-grace", "1"},
                         "metrics");
  Child& encoder = start_encoder("encoder#1");
  Child& first = start_decoder("decoder#1");
  Child& clean = start_capture("clean", "train", 4, "encoder,decoder,metrics");
  ASSERT_EQ(clean.wait_for(120s), 0) << clean.describe();
  // The forged instructions reach aben-metrics alone (Instruction is volatile and no decoder
  // runs now): what is shown here is metrics' rule, not the decoders' (see the next test).
  ASSERT_EQ(first.stop(), 0);
  forge_instructions(partition_, "attacked", 4);
  // Held for the grace period, then rejected (and logged: one line, then the count).
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (metrics.err().find("more like it (unannounced)") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(100ms);
  Child& decoder = start_decoder("decoder#2");
  Child& attacked = start_capture("attacked", "train", 4, "encoder,decoder,metrics");
  ASSERT_EQ(attacked.wait_for(120s), 0) << attacked.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();

  const auto rows = results("attacked");
  ASSERT_EQ(rows.size(), 4u);
  const auto clean_rows = results("clean");
  ASSERT_EQ(clean_rows.size(), 4u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].at("worker_id"), "decoder#2") << rows[k].dump();
    EXPECT_EQ(rows[k].at("seq"), k);  // query order
    EXPECT_EQ(rows[k].at("candidate"), clean_rows[k].at("candidate"));
  }
  const auto got = report_of(run_dir("attacked")), want = report_of(run_dir("clean"));
  for (const char* key : {"Bleu_1", "Bleu_2", "Bleu_3", "Bleu_4", "METEOR", "ROUGE_L", "CIDEr"})
    EXPECT_EQ(got.at(key).get<double>(), want.at(key).get<double>()) << key;
  EXPECT_EQ(got.at("complete"), true) << got.dump();
  EXPECT_EQ(got.at("duplicates"), 0);
  const auto summary = summary_fields(metrics.err(), "final_reports");
  EXPECT_EQ(summary.at("unannounced"), "4") << metrics.err();
  EXPECT_EQ(summary.at("incomplete"), "0");
  EXPECT_NE(metrics.err().find("intruder#1"), std::string::npos) << metrics.err();
  ASSERT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
}

// A decoder reads the Instruction topic to learn which requests are done; it takes "done" only
// from known workers (WorkShare::knows), so forged instructions do not make it skip requests.
TEST_F(PipelineTest, ForgedInstructionsDoNotStopTheDecodersFromAnsweringTheirRequests) {
  Child& metrics = start_metrics({"--announce-grace", "1", "--final-timeout", "10"});
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  ASSERT_TRUE(metrics.running());
  forge_instructions(partition_, "attacked", 4);
  Child& capture = start_capture("attacked", "train", 4, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  EXPECT_EQ(results("attacked").size(), 4u);
  ASSERT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
}

TEST_F(PipelineTest, AForgedRunEndWithAWrongCountGivesAnIncompleteReportAndANonZeroExit) {
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  dds::Participant p;
  dds::Topic<msg::RunControl> topic(p);
  dds::Writer<msg::RunControl> forged(p, topic, dds::writer_qos(dds::topics::kRunControl), {partition_});
  ASSERT_TRUE(forged.wait_for_readers(1, 60s));
  msg::RunControl end;
  end.run_id = "ended";
  end.kind = msg::RunControlKind::kEnd;
  end.query_count = 2;  // the run has 4
  forged.write(end);
  ASSERT_TRUE(forged.wait_for_acks(30s));
  Child& capture = start_capture("ended", "train", 4, "encoder,decoder,metrics");
  const auto rc = metrics.wait_for(120s);
  ASSERT_TRUE(rc.has_value()) << metrics.describe();
  EXPECT_EQ(*rc, kExitIncomplete) << metrics.describe();
  capture.wait_for(120s);
  const auto report = report_of(run_dir("ended"));
  EXPECT_EQ(report.at("complete"), false) << report.dump();
  EXPECT_EQ(report.at("planned"), 4);
  ASSERT_FALSE(report.at("reasons").empty());
  // Which reason comes first depends on whether the capture's own RUN_END (4) reached the metrics
  // before the report was made: then the two markers disagree, else the forged one alone counts 2.
  const std::string first = report.at("reasons")[0];
  EXPECT_TRUE(first == "RUN_END counts 2 queries, RUN_START planned 4" ||
              first == "RUN_END markers disagree: 2 4")
      << report.dump();
  EXPECT_TRUE(report.contains("missing"));
  EXPECT_NE(metrics.out().find("INCOMPLETE"), std::string::npos) << metrics.out();
  EXPECT_EQ(summary_fields(metrics.err(), "final_reports").at("incomplete"), "1");
  ASSERT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
}

TEST_F(PipelineTest, QueriesWithHugeSceneGraphsLeaveMetricsSmall) {
  Child& metrics = start_metrics({"--final-timeout", "2"});
  dds::Participant p;
  dds::Topic<msg::FetchQuery> query_topic(p);
  dds::Topic<msg::RunControl> control_topic(p);
  dds::Writer<msg::FetchQuery> queries(p, query_topic, dds::writer_qos(dds::topics::kFetchQuery),
                                       {partition_});
  dds::Writer<msg::RunControl> control(p, control_topic, dds::writer_qos(dds::topics::kRunControl),
                                       {partition_});
  ASSERT_TRUE(queries.wait_for_readers(1, 60s));
  ASSERT_TRUE(control.wait_for_readers(1, 60s));
  // 40 queries with 10 MB scene graphs (written raw: the sender's own checks may refuse them).
  const std::string huge(10u << 20, ' ');
  constexpr int kQueries = 40;
  for (int k = 0; k < kQueries; ++k) {
    msg::FetchQuery q;
    q.request_id = "big/" + std::to_string(k);
    q.run_id = "big";
    q.seq = static_cast<std::uint64_t>(k);
    q.sample_id = "s" + std::to_string(k);
    q.image = cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
    q.target = {1, 1, 2, 2};
    q.source = {0, 0, 8, 8};
    q.references = {"bring me the cup"};
    auto raw = dds::to_msg(q);
    dds::set_string(raw->scene_graph_json, huge);
    // A reader behind makes the write time out after kPipelineMaxBlocking: retry, as a sender would.
    for (int attempt = 0;; ++attempt) {
      try {
        queries.write_raw(*raw);
        break;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT || attempt >= 30) throw;
      }
    }
  }
  msg::RunControl end;
  end.run_id = "big";
  end.kind = msg::RunControlKind::kEnd;
  end.query_count = kQueries;
  control.write(end);
  ASSERT_TRUE(queries.wait_for_acks(120s));
  const auto rc = metrics.wait_for(120s);
  ASSERT_TRUE(rc.has_value()) << metrics.describe();
  EXPECT_EQ(*rc, kExitIncomplete);  // no instruction came
  const auto summary = summary_fields(metrics.err(), "final_reports");
  const int rss = std::stoi(summary.at("max_rss_mib"));
  std::cerr << "aben-metrics peak RSS under " << kQueries << " x 10 MB scene graphs: " << rss << " MiB\n";
  EXPECT_LT(rss, 256);
  // Over the wire's bound (msg::bounds::kSceneGraph, 1 MiB), each is rejected as it is taken.
  EXPECT_EQ(summary.at("rejected"), std::to_string(kQueries)) << metrics.err();
  EXPECT_NE(metrics.err().find("FetchQuery.scene_graph_json: has 10485760 bytes"), std::string::npos);
  const auto report = report_of(run_dir("big"));
  EXPECT_EQ(report.at("queries_seen"), 0) << report.dump();
  EXPECT_EQ(report.at("complete"), false);
}

}  // namespace
}  // namespace aben::pipeline_test
