// Distributed evaluation: 2 encoders and 2 decoders share the load; one decoder is SIGKILLed
// mid-run and the run still scores every query exactly once.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

const std::map<std::string, std::string>& short_lease() {
  static const std::map<std::string, std::string> env = {
      {"CYCLONEDDS_URI", std::string(std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "") +
                             ",<Discovery><LeaseDuration>2s</LeaseDuration></Discovery>"}};
  return env;
}

TEST_F(PipelineTest, TwoEncodersTwoDecodersShareTheLoadAndSurviveAKilledDecoder) {
  Child& metrics =
      start("aben-metrics", {"--out", (dir_ / "metrics").string(), "--runs", "1", "--threads", "1"},
            "metrics", short_lease());
  Child& e1 = start("aben-encoder",
                    {"--backbone", backbone_.string(), "--instance", "encoder#1", "--dead-after", "1.5"},
                    "encoder1", short_lease());
  Child& e2 = start("aben-encoder",
                    {"--backbone", backbone_.string(), "--instance", "encoder#2", "--dead-after", "1.5"},
                    "encoder2", short_lease());
  Child& d1 =
      start("aben-decoder", {"--model", model_.string(), "--instance", "decoder#1", "--dead-after", "1.5"},
            "decoder1", short_lease());
  Child& victim =
      start("aben-decoder", {"--model", model_.string(), "--instance", "decoder#2", "--dead-after", "1.5"},
            "decoder2", short_lease());
  Child& capture = start("aben-capture",
                         {"--dataset", data_.string(), "--split", "train", "--run-id", "dist", "--rate", "5",
                          "--wait-for", "encoder=2,decoder=2,metrics", "--no-progress"},
                         "capture", short_lease());
  // Kill the victim once it has delivered a result: it dies mid-run, with work assigned to it.
  const bool victim_worked = wait_for_result_from("dist", "decoder#2", capture);
  ASSERT_TRUE(victim_worked) << "decoder#2 never produced a result\n" << victim.describe();
  ASSERT_TRUE(capture.running()) << "the run ended before the kill; make it longer";
  victim.signal(SIGKILL);
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  const int n = std::stoi(summary_fields(capture.out(), "published").at("published"));
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();

  const auto rows = results("dist");
  std::map<std::string, int> seen;
  std::set<std::string> workers;
  for (const auto& r : rows) {
    ++seen[r.at("id").get<std::string>()];
    workers.insert(r.at("worker_id").get<std::string>());
  }
  EXPECT_EQ(static_cast<int>(rows.size()), n);
  EXPECT_EQ(static_cast<int>(seen.size()), n);
  for (const auto& [id, k] : seen) EXPECT_EQ(k, 1) << id;
  EXPECT_TRUE(workers.count("decoder#1"));
  EXPECT_TRUE(workers.count("decoder#2"));
  std::string all_scored = "(";  // appended: GCC 12 warns falsely on "(" + std::string (PR 105651)
  all_scored += std::to_string(n) + " of " + std::to_string(n) + " queries";
  EXPECT_NE(metrics.out().find(all_scored), std::string::npos) << metrics.out();

  EXPECT_EQ(e1.stop(), 0);
  EXPECT_EQ(e2.stop(), 0);
  EXPECT_EQ(d1.stop(), 0);
  const auto s1 = summary_fields(e1.err(), "processed"), s2 = summary_fields(e2.err(), "processed");
  const auto sd = summary_fields(d1.err(), "processed");
  // The encoders split the queries without overlap (nobody died among them).
  EXPECT_EQ(std::stoi(s1.at("processed")) + std::stoi(s2.at("processed")), n);
  EXPECT_GT(std::stoi(s1.at("processed")), 0);
  EXPECT_GT(std::stoi(s2.at("processed")), 0);
  // The survivor redid the victim's unfinished requests.
  EXPECT_GE(std::stoi(sd.at("claimed")), 1) << d1.err();
  EXPECT_NE(d1.err().find("live decoders: decoder#1 \n"), std::string::npos) << d1.err();
}

}  // namespace
}  // namespace aben::pipeline_test
