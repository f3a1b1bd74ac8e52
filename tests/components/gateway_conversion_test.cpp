// aben-gateway's pure steps: a ROS query to the native query (every served encoding, rows read
// with `step`, every malformed query rejected naming the field), the answer's header and
// fields, and a heartbeat as a diagnostic entry.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gateway/gateway.hpp"
#include "support/error_message.hpp"

namespace aben::gateway {
namespace {

// A 5x4 BGR picture of distinct pixels.
cv::Mat picture() {
  cv::Mat bgr(4, 5, CV_8UC3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 40, y * 60, 200 - x * y * 9);
  return bgr;
}

msg::ros::FetchQuery query_of(const cv::Mat& pixels, const std::string& encoding, std::uint32_t pad = 0) {
  msg::ros::FetchQuery q;
  q.header.frame_id = "cam";
  q.query_id = "q1";
  q.image.width = static_cast<std::uint32_t>(pixels.cols);
  q.image.height = static_cast<std::uint32_t>(pixels.rows);
  q.image.encoding = encoding;
  const std::size_t row = pixels.cols * pixels.elemSize();
  q.image.step = static_cast<std::uint32_t>(row) + pad;
  q.image.data.assign(std::size_t{q.image.step} * q.image.height, 0xEE);
  for (int y = 0; y < pixels.rows; ++y)
    std::memcpy(q.image.data.data() + y * q.image.step, pixels.ptr(y), row);
  q.target = {1, 1, 2, 2, false};
  q.source = {0, 0, 4, 5, false};
  return q;
}

std::string rejection(const msg::ros::FetchQuery& q) {
  return test::error_message<std::invalid_argument>([&] { (void)to_native_query(q, "serve", 0, 0); });
}

TEST(GatewayQuery, EveryEncodingGivesTheSamePicture) {
  const cv::Mat bgr = picture();
  cv::Mat rgb, rgba, bgra;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  struct Case {
    cv::Mat pixels;
    const char* encoding;
    msg::PixelEncoding native;
  };
  for (const Case& c :
       {Case{rgb, "rgb8", msg::PixelEncoding::kRgb8}, Case{bgr, "bgr8", msg::PixelEncoding::kBgr8},
        Case{rgba, "rgba8", msg::PixelEncoding::kRgb8}, Case{bgra, "bgra8", msg::PixelEncoding::kBgr8}}) {
    for (std::uint32_t pad : {0u, 3u}) {
      const auto q = to_native_query(query_of(c.pixels, c.encoding, pad), "serve", 7, 42);
      EXPECT_EQ(q.encoding, c.native) << c.encoding;
      cv::Mat as_bgr;
      if (q.encoding == msg::PixelEncoding::kRgb8)
        cv::cvtColor(q.image, as_bgr, cv::COLOR_RGB2BGR);
      else
        as_bgr = q.image;
      EXPECT_EQ(cv::norm(as_bgr, bgr, cv::NORM_INF), 0.0) << c.encoding << " pad " << pad;
    }
  }
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  const auto q = to_native_query(query_of(gray, "mono8", 1), "serve", 7, 42);
  EXPECT_EQ(q.image.type(), CV_8UC3);
  EXPECT_EQ(q.image.at<cv::Vec3b>(2, 3)[0], gray.at<std::uint8_t>(2, 3));
  EXPECT_EQ(q.image.at<cv::Vec3b>(2, 3)[2], gray.at<std::uint8_t>(2, 3));
}

TEST(GatewayQuery, TheNativeQueryIsOneOfTheServiceRun) {
  const auto q = to_native_query(query_of(picture(), "bgr8"), "serve-1", 7, 42);
  EXPECT_EQ(q.run_id, "serve-1");
  EXPECT_EQ(q.seq, 7u);
  EXPECT_EQ(q.request_id, "serve-1/7");
  EXPECT_EQ(q.sample_id, "q1");
  EXPECT_EQ(q.capture_time_ns, 42);
  EXPECT_EQ(q.target.x, 1.0f);
  EXPECT_EQ(q.target.w, 2.0f);  // RegionOfInterest.width
  EXPECT_EQ(q.source.h, 4.0f);  // RegionOfInterest.height
  EXPECT_TRUE(q.references.empty());
}

TEST(GatewayQuery, MalformedQueriesAreRejectedNamingTheField) {
  const cv::Mat bgr = picture();
  auto q = query_of(bgr, "yuv422");
  EXPECT_EQ(rejection(q),
            "FetchQuery.image.encoding: 'yuv422' is not served (rgb8, bgr8, rgba8, bgra8, mono8)");
  q = query_of(bgr, "bgr8");
  q.image.data.pop_back();
  EXPECT_EQ(rejection(q), "FetchQuery.image.data: 59 bytes, expected step*height = 15*4 = 60");
  q = query_of(bgr, "bgr8");
  q.image.step = 14;
  EXPECT_EQ(rejection(q), "FetchQuery.image.step: 14 bytes, less than width*channels = 5*3 = 15");
  q = query_of(bgr, "bgr8");
  q.target.x_offset = 4;
  EXPECT_EQ(rejection(q),
            "FetchQuery.target: region x_offset=4 y_offset=1 width=2 height=2 leaves the 5x4 image");
  q = query_of(bgr, "bgr8");
  q.source.width = 0;
  EXPECT_EQ(rejection(q), "FetchQuery.source: empty region 0x4");
  q = query_of(bgr, "bgr8");
  q.image.width = 0;
  EXPECT_EQ(rejection(q).rfind("FetchQuery.image.width: image size 0x4", 0), 0u);
}

TEST(GatewayAnswer, CarriesTheQueriesHeaderUnchanged) {
  msg::Instruction i;
  i.text = "bring me the cup";
  i.log_prob = -2.5f;
  i.model_id = "m@1";
  const msg::ros::Header h{{12, 34}, "head_camera"};
  const auto a = to_ros_instruction(i, h, "q9");
  EXPECT_EQ(a.header.stamp.sec, 12);
  EXPECT_EQ(a.header.stamp.nanosec, 34u);
  EXPECT_EQ(a.header.frame_id, "head_camera");
  EXPECT_EQ(a.query_id, "q9");
  EXPECT_EQ(a.instruction, "bring me the cup");
  EXPECT_EQ(a.log_probability, -2.5f);
  EXPECT_EQ(a.model_id, "m@1");
}

TEST(GatewayDiagnostics, HeartbeatsBecomeEntriesWithCountsAndTheLastReason) {
  msg::ComponentStatus st;
  st.kind = msg::ComponentKind::kDecoder;
  st.instance_id = "decoder#2";
  st.host = "robot";
  st.state = msg::ComponentState::kRunning;
  st.processed_count = 11;
  st.rejected_count = 2;
  st.last_error = "EncodedFeatures.scene: wrong size";
  st.status_time_ns = 1'000'000'000;
  auto d = to_diagnostic(st, 2'000'000'000, 3'000'000'000);
  EXPECT_EQ(d.level, msg::ros::DiagnosticLevel::kOk);
  EXPECT_EQ(d.name, "aben/decoder#2");
  EXPECT_EQ(d.hardware_id, "robot");
  EXPECT_EQ(d.message, "running; last error: EncodedFeatures.scene: wrong size");
  std::map<std::string, std::string> v;
  for (const auto& kv : d.values) v[kv.key] = kv.value;
  EXPECT_EQ(v["served"], "11");
  EXPECT_EQ(v["rejected"], "2");
  EXPECT_EQ(v["last_reason"], st.last_error);
  EXPECT_EQ(v["kind"], "decoder");

  st.state = msg::ComponentState::kFailed;
  EXPECT_EQ(to_diagnostic(st, 2'000'000'000, 3'000'000'000).level, msg::ros::DiagnosticLevel::kError);
  st.state = msg::ComponentState::kStarting;
  EXPECT_EQ(to_diagnostic(st, 2'000'000'000, 3'000'000'000).level, msg::ros::DiagnosticLevel::kWarn);
  d = to_diagnostic(st, 10'000'000'000, 3'000'000'000);  // 9 s without a heartbeat
  EXPECT_EQ(d.level, msg::ros::DiagnosticLevel::kStale);
  EXPECT_EQ(d.message.rfind("no heartbeat for 9 s (last state starting)", 0), 0u) << d.message;
}

}  // namespace
}  // namespace aben::gateway
