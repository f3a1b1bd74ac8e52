// The full pipeline over a small split: capture -> encoder -> decoder -> metrics, real
// processes on the loopback config; the metrics' final numbers equal aben-eval's on the same
// predictions; malformed samples leave every component running and counted.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "aben/data/dataset.hpp"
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

}  // namespace
}  // namespace aben::pipeline_test
