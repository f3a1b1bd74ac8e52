// The full pipeline over a small split: capture -> encoder -> decoder -> metrics, real
// processes on the loopback config; the metrics' final numbers equal aben-eval's on the same
// predictions; malformed samples leave every component running and counted.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "aben/data/dataset.hpp"
#include "aben/dds/dds.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

TEST_F(PipelineTest, FullPipelineScoresEveryQueryOnceAndAgreesWithAbenEval) {
  const auto ds = data::load_dataset(data_);
  const int n = static_cast<int>(ds.samples(data::Split::kTrain).size());
  ASSERT_GE(n, 10);
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  Child& capture = start_capture("full", "train", 0, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  const auto cap = summary_fields(capture.out(), "published");
  EXPECT_EQ(cap.at("published"), std::to_string(n));
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();

  // Every query scored exactly once.
  const auto rows = results("full");
  ASSERT_EQ(static_cast<int>(rows.size()), n);
  std::set<std::string> ids;
  for (const auto& r : rows) {
    ids.insert(r.at("id").get<std::string>());
    EXPECT_FALSE(r.at("references").empty());
    EXPECT_EQ(r.at("worker_id"), "decoder#1");
    EXPECT_TRUE(r.at("referential").is_boolean()) << r.dump();
  }
  EXPECT_EQ(static_cast<int>(ids.size()), n);
  // The metric table was printed when the run completed.
  EXPECT_NE(metrics.out().find("== aben-metrics: run full"), std::string::npos) << metrics.out();
  EXPECT_NE(metrics.out().find("CIDEr"), std::string::npos);

  // aben-eval on the same predictions gives the same numbers, to the last bit.
  const auto jsonl = (run_dir("full") / "results.jsonl").string();
  Child eval({bin("aben-eval"), "--predictions", jsonl, "--references", jsonl, "--format", "json",
              "--threads", "1", "--quiet"},
             (dir_ / "eval").string());
  ASSERT_EQ(eval.wait_for(120s), 0) << eval.describe();
  const auto want = nlohmann::json::parse(eval.out());
  std::ifstream rf(run_dir("full") / "report.json");
  const auto got = nlohmann::json::parse(rf);
  for (const char* k : {"Bleu_1", "Bleu_2", "Bleu_3", "Bleu_4", "METEOR", "ROUGE_L", "CIDEr"})
    EXPECT_EQ(got.at(k).get<double>(), want.at(k).get<double>()) << k;
  EXPECT_TRUE(std::filesystem::exists(run_dir("full") / "report.csv"));

  // Clean shutdown on SIGTERM.
  EXPECT_EQ(encoder.stop(), 0) << encoder.describe();
  EXPECT_EQ(decoder.stop(), 0) << decoder.describe();
  EXPECT_EQ(summary_fields(decoder.err(), "processed").at("processed"), std::to_string(n));
}

TEST_F(PipelineTest, MalformedSamplesAreCountedAndEveryComponentKeepsRunning) {
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  Child& capture = start_capture("faults", "train", 6, "encoder,decoder,metrics",
                                 {"--inject-faults", "image,box,features"});
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  EXPECT_EQ(summary_fields(capture.out(), "faults").at("faults"), "3");
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  EXPECT_EQ(results("faults").size(), 6u);  // the good queries all went through
  EXPECT_TRUE(encoder.running());
  EXPECT_TRUE(decoder.running());
  ASSERT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
  const auto enc = summary_fields(encoder.err(), "processed");
  const auto dec = summary_fields(decoder.err(), "processed");
  EXPECT_EQ(enc.at("processed"), "6");
  EXPECT_EQ(enc.at("rejected"), "2");  // the corrupt image and the box outside the image
  EXPECT_EQ(dec.at("processed"), "6");
  EXPECT_EQ(dec.at("rejected"), "1");  // the wrong-size feature message
  EXPECT_NE(encoder.err().find("FetchQuery.image.data"), std::string::npos) << encoder.err();
  EXPECT_NE(encoder.err().find("FetchQuery.target"), std::string::npos);
  EXPECT_NE(decoder.err().find("EncodedFeatures.target_feature"), std::string::npos) << decoder.err();
  const auto met = summary_fields(metrics.err(), "final_reports");
  EXPECT_EQ(met.at("scored"), "6");
}

TEST_F(PipelineTest, BadRunIdsAreRejectedAndMetricsWritesOnlyUnderItsFolder) {
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  // Instructions and run markers whose run ids are empty, "..", or 300 characters long, written
  // raw (their own validation would refuse them) on the run's partition before the run.
  dds::Participant p;
  dds::Topic<msg::Instruction> instruction_topic(p);
  dds::Topic<msg::RunControl> control_topic(p);
  dds::Writer<msg::Instruction> forged(p, instruction_topic, dds::writer_qos(dds::topics::kInstruction),
                                       {partition_});
  dds::Writer<msg::RunControl> forged_end(p, control_topic, dds::writer_qos(dds::topics::kRunControl),
                                          {partition_});
  ASSERT_TRUE(forged.wait_for_readers(1, 60s));
  ASSERT_TRUE(forged_end.wait_for_readers(1, 60s));
  const std::vector<std::string> bad{"", "..", std::string(300, 'r')};
  for (const std::string& run : bad) {
    msg::Instruction i;
    i.request_id = "forged/0";
    i.run_id = "forged";
    i.text = "bring me the cup";
    auto raw = dds::to_msg(i);
    dds::set_string(raw->run_id, run);
    forged.write_raw(*raw);
    msg::RunControl end;
    end.run_id = "forged";
    end.kind = msg::RunControlKind::kEnd;
    auto raw_end = dds::to_msg(end);
    dds::set_string(raw_end->run_id, run);
    forged_end.write_raw(*raw_end);
  }
  ASSERT_TRUE(forged.wait_for_acks(30s));
  Child& capture = start_capture("honest", "train", 4, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();  // alive until the honest run's report
  EXPECT_EQ(results("honest").size(), 4u);
  EXPECT_NE(metrics.err().find("Instruction.run_id"), std::string::npos) << metrics.err();
  EXPECT_NE(metrics.err().find("RunControl.run_id"), std::string::npos) << metrics.err();
  EXPECT_GE(std::stoi(summary_fields(metrics.err(), "final_reports").at("rejected")), 3);
  // Nothing outside <out>: "<out>/.." is the test folder, which holds no results of its own.
  EXPECT_FALSE(std::filesystem::exists(dir_ / "results.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "report.json"));
  for (const auto& entry : std::filesystem::directory_iterator(dir_ / "metrics"))
    EXPECT_EQ(entry.path().filename(), "honest") << entry.path();
  ASSERT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
}

}  // namespace
}  // namespace aben::pipeline_test
