// Dynamic batching in aben-decoder (--batch N --batch-wait MS), real processes on the loopback
// config: batched decoders (two of them, sharing the work) give every query the sentence a
// batch-1 decoder gives it, a lone query waits the bound, not longer, and a batching decoder
// SIGKILLed mid-run leaves its work to the other, which claims it.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "aben/data/dataset.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

std::map<std::string, std::string> sentences(const std::vector<nlohmann::json>& rows) {
  std::map<std::string, std::string> out;
  for (const auto& r : rows) out[r.at("sample_id").get<std::string>()] = r.at("candidate").get<std::string>();
  return out;
}

TEST_F(PipelineTest, BatchedDecodersGiveTheSentencesOfBatchOneAndShareTheWork) {
  const auto ds = data::load_dataset(data_);
  const int n = static_cast<int>(ds.samples(data::Split::kTrain).size());
  ASSERT_GE(n, 10);
  Child& metrics = start(
      "aben-metrics",
      {"--out", (dir_ / "metrics").string(), "--runs", "2", "--threads", "1", "--instance", "metrics#1"},
      "metrics");
  start_encoder("encoder#1");
  {
    Child& one = start_decoder("decoder#1");
    Child& capture = start_capture("batch1", "train", 0, "encoder,decoder,metrics");
    ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
    ASSERT_EQ(one.stop(), 0) << one.describe();
    EXPECT_EQ(summary_fields(one.err(), "batches").at("batches"), std::to_string(n));  // one per call
  }
  // Two batching decoders; the capture publishes as fast as its window lets it, so queries
  // arrive together. The first instance waits for the second (--wait-for decoder=2).
  Child& a = start_decoder("decoder#2", {"--batch", "4", "--batch-wait", "200"});
  Child& b = start_decoder("decoder#3", {"--batch", "4", "--batch-wait", "200"});
  Child& capture = start_capture("batch4", "train", 0, "encoder,decoder=2,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  ASSERT_EQ(a.stop(), 0) << a.describe();
  ASSERT_EQ(b.stop(), 0) << b.describe();

  const auto one = sentences(results("batch1")), four = sentences(results("batch4"));
  ASSERT_EQ(static_cast<int>(one.size()), n);
  ASSERT_EQ(static_cast<int>(four.size()), n);  // every query answered, by one worker
  for (const auto& [id, text] : one) EXPECT_EQ(four.at(id), text) << id;
  std::uint64_t processed = 0, batches = 0;
  for (Child* d : {&a, &b}) {
    const auto s = summary_fields(d->err(), "batches");
    processed += std::stoull(s.at("processed"));
    batches += std::stoull(s.at("batches"));
  }
  EXPECT_GE(processed, static_cast<std::uint64_t>(n));  // duplicates only around view changes
  EXPECT_LT(batches, processed) << "no query shared a batch";
  std::set<std::string> workers;
  for (const auto& r : results("batch4")) workers.insert(r.at("worker_id").get<std::string>());
  EXPECT_EQ(workers, (std::set<std::string>{"decoder#2", "decoder#3"}));
}

TEST_F(PipelineTest, ALoneQueryWaitsTheBatchBoundAndNoLonger) {
  constexpr double kBoundMs = 1500;
  Child& metrics = start_metrics();
  start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1", {"--batch", "8", "--batch-wait", "1500"});
  Child& capture = start_capture("lone", "train", 1, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  const auto rows = results("lone");
  ASSERT_EQ(rows.size(), 1u);
  const double latency = rows[0].at("latency_ms").get<double>();
  EXPECT_GE(latency, kBoundMs) << "the decoder did not wait for more queries";
  // The bound plus encode, decode and transport (tens of ms idle); generous for a loaded host.
  EXPECT_LT(latency, kBoundMs + 3000) << "the lone query was held past the bound";
  ASSERT_EQ(decoder.stop(), 0) << decoder.describe();
  EXPECT_EQ(summary_fields(decoder.err(), "batches").at("batches"), "1");
}

TEST_F(PipelineTest, ABatchingDecoderKilledMidRunLeavesItsWorkToTheOther) {
  // A short lease, as distributed_test: the dead decoder's heartbeats stop counting within 1.5 s.
  const std::map<std::string, std::string> env = {
      {"CYCLONEDDS_URI", std::string(std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "") +
                             ",<Discovery><LeaseDuration>2s</LeaseDuration></Discovery>"}};
  const std::vector<std::string> batching{"--batch", "4", "--batch-wait", "300", "--dead-after", "1.5"};
  auto decoder_args = [&](const std::string& id) {
    std::vector<std::string> a{"--model", model_.string(), "--instance", id};
    a.insert(a.end(), batching.begin(), batching.end());
    return a;
  };
  Child& metrics =
      start("aben-metrics", {"--out", (dir_ / "metrics").string(), "--runs", "1", "--threads", "1"},
            "metrics", env);
  start("aben-encoder", {"--backbone", backbone_.string(), "--instance", "encoder#1", "--dead-after", "1.5"},
        "encoder1", env);
  Child& survivor = start("aben-decoder", decoder_args("decoder#1"), "decoder1", env);
  Child& victim = start("aben-decoder", decoder_args("decoder#2"), "decoder2", env);
  Child& capture = start("aben-capture",
                         {"--dataset", data_.string(), "--split", "train", "--run-id", "killed", "--rate",
                          "5", "--wait-for", "encoder,decoder=2,metrics", "--no-progress"},
                         "capture", env);
  const bool victim_worked = wait_for_result_from("killed", "decoder#2", capture);
  ASSERT_TRUE(victim_worked) << "decoder#2 never produced a result\n" << victim.describe();
  ASSERT_TRUE(capture.running()) << "the run ended before the kill; make it longer";
  victim.signal(SIGKILL);
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  const int n = std::stoi(summary_fields(capture.out(), "published").at("published"));
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  std::map<std::string, int> seen;
  for (const auto& r : results("killed")) ++seen[r.at("id").get<std::string>()];
  EXPECT_EQ(static_cast<int>(seen.size()), n);
  for (const auto& [id, k] : seen) EXPECT_EQ(k, 1) << id;
  ASSERT_EQ(survivor.stop(), 0) << survivor.describe();
  const auto s = summary_fields(survivor.err(), "claimed");
  EXPECT_GE(std::stoi(s.at("claimed")), 1) << survivor.err();
}

}  // namespace
}  // namespace aben::pipeline_test
