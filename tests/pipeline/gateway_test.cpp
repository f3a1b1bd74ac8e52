// aben-gateway (docs/ros2.md) between real processes: a ROS 2-like client on the ROS face
// (Cyclone, the rosidl-named types, ROS 2's QoS, another domain than the native side) sends
// fetch queries; the native encoder and decoder serve them; the answers carry the queries'
// headers and equal the native pipeline's sentences; malformed queries are counted and the
// next one is served; the sensor-data QoS is served once; /diagnostics relays the workers.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>

#include "aben/data/dataset.hpp"
#include "aben/dds/dds.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

msg::ros::RegionOfInterest roi(const Box& b) {
  return {static_cast<std::uint32_t>(b.x), static_cast<std::uint32_t>(b.y), static_cast<std::uint32_t>(b.h),
          static_cast<std::uint32_t>(b.w), false};
}

// A ROS query of a BGR image in `encoding` (rgb8, bgr8, rgba8, bgra8, mono8), rows padded to
// `step` bytes (0: packed).
msg::ros::FetchQuery ros_query(const std::string& id, const cv::Mat& bgr, const Box& target,
                               const Box& source, const std::string& encoding = "rgb8",
                               std::uint32_t pad = 0) {
  cv::Mat m;
  int channels = 3;
  if (encoding == "rgb8") cv::cvtColor(bgr, m, cv::COLOR_BGR2RGB);
  if (encoding == "bgr8") m = bgr;
  if (encoding == "rgba8") cv::cvtColor(bgr, m, cv::COLOR_BGR2RGBA), channels = 4;
  if (encoding == "bgra8") cv::cvtColor(bgr, m, cv::COLOR_BGR2BGRA), channels = 4;
  if (encoding == "mono8") cv::cvtColor(bgr, m, cv::COLOR_BGR2GRAY), channels = 1;
  msg::ros::FetchQuery q;
  q.header.stamp = {1700000000 + static_cast<std::int32_t>(id.size()), 123456789};
  q.header.frame_id = "head_camera/" + id;
  q.query_id = id;
  q.image.header = q.header;
  q.image.height = static_cast<std::uint32_t>(bgr.rows);
  q.image.width = static_cast<std::uint32_t>(bgr.cols);
  q.image.encoding = encoding;
  q.image.step = static_cast<std::uint32_t>(bgr.cols * channels) + pad;
  q.image.data.assign(std::size_t{q.image.step} * q.image.height, 0);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(q.image.data.data() + std::size_t{q.image.step} * y, m.ptr(y),
                std::size_t(m.cols) * channels);
  q.target = roi(target);
  q.source = roi(source);
  return q;
}

class GatewayTest : public PipelineTest {
 protected:
  void SetUp() override {
    PipelineTest::SetUp();
    // A ROS domain of this test's own, not the native side's.
    ros_domain_ = 100 + static_cast<int>(::getpid() % 100);
    ros_.emplace(static_cast<dds_domainid_t>(ros_domain_));
    query_topic_.emplace(*ros_);
    answer_topic_.emplace(*ros_);
    diagnostics_topic_.emplace(*ros_);
    queries_.emplace(*ros_, *query_topic_, dds::writer_qos(dds::topics::kRosFetchQuery));
    answers_.emplace(*ros_, *answer_topic_, dds::reader_qos(dds::topics::kRosFetchInstruction));
    diagnostics_.emplace(*ros_, *diagnostics_topic_, dds::reader_qos(dds::topics::kRosDiagnostics));
  }

  Child& start_service() {
    start_encoder("encoder#1");
    start_decoder("decoder#1", {"--beam", "1"});
    Child& g = start("aben-gateway",
                     {"--ros-domain", std::to_string(ros_domain_), "--instance", "gateway#1", "--run-id",
                      "served", "--diagnostics-period", "0.2"},
                     "gateway");
    EXPECT_TRUE(g.wait_for_log("ready", 120s)) << g.describe();
    EXPECT_TRUE(queries_->wait_for_readers(1, 30s));
    EXPECT_TRUE(answers_->wait_for_writers(1, 30s));
    return g;
  }

  // Answers until `n` arrived or `timeout` passed.
  std::vector<msg::ros::FetchInstruction> take_answers(std::size_t n, std::chrono::seconds timeout) {
    std::vector<msg::ros::FetchInstruction> got;
    const auto deadline = Clock::now() + timeout;
    while (got.size() < n && Clock::now() < deadline) {
      for (auto& a : answers_->take().samples) got.push_back(std::move(a));
      std::this_thread::sleep_for(20ms);
    }
    return got;
  }

  int ros_domain_ = 0;
  std::optional<dds::Participant> ros_;
  std::optional<dds::Topic<msg::ros::FetchQuery>> query_topic_;
  std::optional<dds::Topic<msg::ros::FetchInstruction>> answer_topic_;
  std::optional<dds::Topic<msg::ros::DiagnosticArray>> diagnostics_topic_;
  std::optional<dds::Writer<msg::ros::FetchQuery>> queries_;
  std::optional<dds::Reader<msg::ros::FetchInstruction>> answers_;
  std::optional<dds::Reader<msg::ros::DiagnosticArray>> diagnostics_;
};

TEST_F(GatewayTest, AnswersCarryTheQueriesHeadersAndEqualTheNativePipelinesSentences) {
  // The native pipeline's sentences for the test split.
  const auto ds = data::load_dataset(data_);
  Child& metrics = start_metrics();
  Child& gateway = start_service();
  Child& capture = start_capture("offline", "test", 0, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  std::map<std::string, std::string> offline;
  for (const auto& r : results("offline")) offline[r.at("sample_id")] = r.at("candidate");
  ASSERT_EQ(offline.size(), ds.samples(data::Split::kTest).size());
  ASSERT_GE(offline.size(), 2u);

  std::map<std::string, msg::ros::Header> sent;
  for (const data::Sample* s : ds.samples(data::Split::kTest)) {
    if (!offline.count(s->id)) continue;
    const auto q = ros_query(s->id, ds.load_image(*s), s->target_box, s->source_box);
    queries_->write(q);
    sent[s->id] = q.header;
  }
  const auto answers = take_answers(sent.size(), 60s);
  ASSERT_EQ(answers.size(), sent.size()) << gateway.describe();
  for (const auto& a : answers) {
    ASSERT_TRUE(sent.count(a.query_id)) << a.query_id;
    EXPECT_EQ(a.header.frame_id, sent[a.query_id].frame_id);
    EXPECT_EQ(a.header.stamp.sec, sent[a.query_id].stamp.sec);
    EXPECT_EQ(a.header.stamp.nanosec, sent[a.query_id].stamp.nanosec);
    EXPECT_EQ(a.instruction, offline[a.query_id]) << a.query_id;
    EXPECT_FALSE(a.model_id.empty());
    EXPECT_LT(a.log_probability, 0.0f);
  }
  EXPECT_EQ(gateway.stop(), 0);
  const auto s = summary_fields(gateway.err(), "received");
  EXPECT_EQ(s.at("received"), std::to_string(sent.size()));
  EXPECT_EQ(s.at("served"), std::to_string(sent.size()));
  EXPECT_EQ(s.at("rejected"), "0");
}

TEST_F(GatewayTest, MalformedQueriesAreCountedAndEveryEncodingIsServed) {
  Child& gateway = start_service();
  const auto ds = data::load_dataset(data_);
  const data::Sample& s = ds.samples().front();
  const cv::Mat bgr = ds.load_image(s);
  auto unknown = ros_query("yuv", bgr, s.target_box, s.source_box);
  unknown.image.encoding = "yuv422";
  auto outside = ros_query("outside", bgr, s.target_box, s.source_box);
  outside.target.x_offset = static_cast<std::uint32_t>(bgr.cols) - 1;
  auto short_data = ros_query("short", bgr, s.target_box, s.source_box);
  short_data.image.data.resize(short_data.image.data.size() - 7);
  for (const auto& bad : {unknown, outside, short_data}) queries_->write(bad);
  std::set<std::string> served;
  for (const std::string encoding : {"bgr8", "rgba8", "bgra8", "mono8"}) {
    queries_->write(
        ros_query(encoding, bgr, s.target_box, s.source_box, encoding, encoding == "mono8" ? 5 : 0));
    for (const auto& a : take_answers(1, 60s)) served.insert(a.query_id);  // one at a time: KEEP_LAST 10
  }
  EXPECT_EQ(served, (std::set<std::string>{"bgr8", "rgba8", "bgra8", "mono8"}));
  EXPECT_TRUE(take_answers(1, 1s).empty());  // nothing for the malformed ones

  // The gateway's diagnostic entry counts them, with the last reason naming the field.
  bool seen = false;
  for (const auto deadline = Clock::now() + 10s; !seen && Clock::now() < deadline;) {
    for (const auto& array : diagnostics_->take().samples)
      for (const auto& st : array.status) {
        if (st.name != "aben/gateway#1") continue;
        std::map<std::string, std::string> v;
        for (const auto& kv : st.values) v[kv.key] = kv.value;
        if (v["served"] == "4") {
          EXPECT_EQ(v["rejected"], "3");
          EXPECT_NE(v["last_reason"].find("FetchQuery.image.data"), std::string::npos) << v["last_reason"];
          seen = true;
        }
      }
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(gateway.stop(), 0);
  const std::string log = gateway.err();
  EXPECT_NE(log.find("FetchQuery.image.encoding: 'yuv422' is not served"), std::string::npos) << log;
  const auto summary = summary_fields(log, "received");
  EXPECT_EQ(summary.at("received"), "7");
  EXPECT_EQ(summary.at("served"), "4");
  EXPECT_EQ(summary.at("rejected"), "3");
}

TEST_F(GatewayTest, SensorDataPublishersAreServedOnceAndDiagnosticsRelayTheWorkers) {
  Child& gateway = start_service();
  dds::Writer<msg::ros::FetchQuery> camera(*ros_, *query_topic_, dds::ros_sensor_data_qos());
  ASSERT_TRUE(camera.wait_for_readers(1, 30s));
  const auto ds = data::load_dataset(data_);
  const data::Sample& s = ds.samples().front();
  camera.write(ros_query("best-effort", ds.load_image(s), s.target_box, s.source_box));
  auto got = take_answers(1, 60s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].query_id, "best-effort");
  // A reliable writer's query matches both of the gateway's readers: still answered once.
  queries_->write(ros_query("reliable", ds.load_image(s), s.target_box, s.source_box));
  got = take_answers(2, 5s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].query_id, "reliable");

  std::set<std::string> names;
  for (const auto deadline = Clock::now() + 10s; names.size() < 3 && Clock::now() < deadline;) {
    for (const auto& array : diagnostics_->take().samples) {
      names.clear();
      for (const auto& st : array.status) {
        names.insert(st.name);
        std::set<std::string> keys;
        for (const auto& kv : st.values) keys.insert(kv.key);
        EXPECT_TRUE(keys.count("served") && keys.count("rejected") && keys.count("last_reason")) << st.name;
      }
    }
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(names, (std::set<std::string>{"aben/gateway#1", "aben/encoder#1", "aben/decoder#1"}));
  EXPECT_EQ(gateway.stop(), 0);
}

}  // namespace
}  // namespace aben::pipeline_test
