// Dynamic batching in aben-decoder (--batch N --batch-wait MS), real processes on the loopback
// config: batched decoders (two of them, sharing the work) give every query the sentence a
// batch-1 decoder gives it, and a lone query waits the bound, not longer.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <set>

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

}  // namespace
}  // namespace aben::pipeline_test
