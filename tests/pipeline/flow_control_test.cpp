// Flow control (docs/reliability.md): bursts of queries at full rate complete, each scored
// exactly once, with tiny and full-size images, 1+1 and 2+2 workers, beside a writer that
// ignores flow control; and every worker holds about the capture's --window, not the burst.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <set>

#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

class FlowControlTest : public PipelineTest {
 protected:
  // A PNG of random pixels, w x h.
  std::string write_image(int w, int h) const {
    cv::Mat m(h, w, CV_8UC3);
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
    const auto path = dir_ / ("random" + std::to_string(w) + "x" + std::to_string(h) + ".png");
    EXPECT_TRUE(cv::imwrite(path.string(), m));
    return path.string();
  }
  Child& start_image_capture(const std::string& instance, const std::string& run_id, const std::string& image,
                             const std::string& boxes_of, int repeat, std::vector<std::string> extra) {
    const bool tiny = boxes_of == "tiny";
    std::vector<std::string> a{"--image",       image,
                               "--target",      tiny ? "1,1,4,4" : "100,100,120,90",
                               "--source",      tiny ? "0,0,8,8" : "0,0,640,480",
                               "--repeat",      std::to_string(repeat),
                               "--rate",        "0",
                               "--run-id",      run_id,
                               "--no-progress", "--instance",
                               instance};
    a.insert(a.end(), extra.begin(), extra.end());
    return start("aben-capture", a, instance);
  }
  // Every request of the run scored exactly once.
  void expect_each_scored_once(const std::string& run_id, std::size_t n) const {
    std::set<std::string> ids;
    const auto rows = results(run_id);
    for (const auto& r : rows) ids.insert(r.at("id").get<std::string>());
    EXPECT_EQ(rows.size(), n) << run_id;
    EXPECT_EQ(ids.size(), n) << run_id;
  }
};

TEST_F(FlowControlTest, ABurstOfTinyQueriesBesideAFloodCompletesEachScoredOnce) {
  const std::string tiny = write_image(8, 8);
  Child& metrics = start("aben-metrics",  // --runs 2: the flood's run ends too
                         {"--out", (dir_ / "metrics").string(), "--runs", "2", "--threads", "1"}, "metrics");
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1", {"--beam", "1"});
  Child& honest = start_image_capture("capture#1", "burst", tiny, "tiny", 400,
                                      {"--wait-for", "encoder,decoder,metrics", "--window", "16"});
  // A third-party writer of 400 valid queries on a run of its own, ignoring flow control. It
  // waits for metrics too: queries written before metrics' reader matched would never be seen
  // (volatile durability), and the flood's run would end incomplete.
  Child& flood = start_image_capture("flood#1", "flood", tiny, "tiny", 400,
                                     {"--wait-for", "encoder,decoder,metrics", "--window", "0"});
  ASSERT_EQ(honest.wait_for(240s), 0) << honest.describe();
  ASSERT_EQ(flood.wait_for(240s), 0) << flood.describe();
  ASSERT_EQ(metrics.wait_for(240s), 0) << metrics.describe();
  expect_each_scored_once("burst", 400);
  const auto s = summary_fields(honest.out(), "published");
  EXPECT_EQ(s.at("published"), "400");
  EXPECT_EQ(s.at("unanswered"), "0");
  EXPECT_EQ(encoder.stop(), 0);
  EXPECT_EQ(decoder.stop(), 0);
  // The honest run's 400 and the flood's 400 all went through: nothing stalled.
  EXPECT_EQ(summary_fields(decoder.err(), "processed").at("processed"), "800") << decoder.err();
}

TEST_F(FlowControlTest, TwoEncodersAndTwoDecodersHoldAboutTheWindowOfFullSizeImages) {
  const std::string vga = write_image(640, 480);
  Child& metrics = start_metrics();
  std::vector<Child*> workers{&start_encoder("encoder#1"), &start_encoder("encoder#2"),
                              &start_decoder("decoder#1", {"--beam", "1"}),
                              &start_decoder("decoder#2", {"--beam", "1"})};
  const int window = 8;
  Child& capture =
      start_image_capture("capture#1", "vga", vga, "vga", 120,
                          {"--wait-for", "encoder=2,decoder=2,metrics", "--window", std::to_string(window)});
  ASSERT_EQ(capture.wait_for(240s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(240s), 0) << metrics.describe();
  expect_each_scored_once("vga", 120);
  std::uint64_t processed = 0;
  for (Child* w : workers) {
    EXPECT_EQ(w->stop(), 0) << w->describe();
    const auto s = summary_fields(w->err(), "processed");
    // A worker sees every query (it parks its peer's share): without the window it would hold
    // up to all 120. Slack for answers seen before the peer's output that freed them: 18 of a
    // window of 8 was seen under a parallel ctest on 2 cores (2026-12-24).
    EXPECT_LE(std::stoi(s.at("held_max")), 3 * window) << w->err();
    processed += std::stoull(s.at("processed"));
  }
  EXPECT_GE(processed, 2u * 120u);  // each query encoded and decoded (more only around a view change)
}

}  // namespace
}  // namespace aben::pipeline_test
