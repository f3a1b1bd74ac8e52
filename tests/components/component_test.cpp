// StatusTracker and the JSON views of the messages (components/component).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>

#include "aben/dds/dds.hpp"
#include "component/msg_json.hpp"
#include "component/node.hpp"
#include "component/status.hpp"

namespace aben::component {
namespace {

// Both markers of a run reach a reader that joins after they were written (the capture's
// writer can see a reader before that reader sees the writer; see dds::QosProfile::kRunMarkers).
TEST(RunControlQos, ALateReaderGetsBothMarkersOfARun) {
  dds::Participant p;
  dds::Topic<msg::RunControl> topic(p);
  const std::vector<std::string> part{"run-control-qos-" + std::to_string(::getpid())};
  dds::Writer<msg::RunControl> writer(p, topic, dds::writer_qos(dds::topics::kRunControl), part);
  msg::RunControl rc;
  rc.run_id = "late";
  rc.kind = msg::RunControlKind::kStart;
  rc.query_count = 3;
  writer.write(rc);
  rc.kind = msg::RunControlKind::kEnd;
  writer.write(rc);  // the same instance (key run_id) as RUN_START
  dds::Reader<msg::RunControl> late(p, topic, dds::reader_qos(dds::topics::kRunControl), part);
  dds::WaitSet ws(p);
  ws.attach(late.data_condition(), 1);
  std::vector<msg::RunControl> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    ws.wait(std::chrono::milliseconds(200));
    for (auto& s : late.take().samples) got.push_back(std::move(s));
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].kind, msg::RunControlKind::kStart);
  EXPECT_EQ(got[1].kind, msg::RunControlKind::kEnd);
}

TEST(StatusTracker, CountsAndMeanLatency) {
  StatusTracker t(msg::ComponentKind::kEncoder, "encoder#1", "host", 42);
  t.processed(10);
  t.processed(20);
  t.rejected("FetchQuery.target: outside");
  t.set_queue_length(3);
  t.set_state(msg::ComponentState::kRunning);
  const auto s = t.snapshot(123);
  EXPECT_EQ(s.processed_count, 2u);
  EXPECT_EQ(s.rejected_count, 1u);
  EXPECT_DOUBLE_EQ(s.mean_latency_ms, 15.0);
  EXPECT_EQ(s.queue_length, 3u);
  EXPECT_EQ(s.last_error, "FetchQuery.target: outside");
  EXPECT_EQ(s.state, msg::ComponentState::kRunning);
  EXPECT_EQ(s.status_time_ns, 123);
  EXPECT_EQ(s.pid, 42);
  msg::validate(s);
}

TEST(Base64, RoundTripsEveryLengthAndRejectsGarbage) {
  for (std::size_t n = 0; n < 20; ++n) {
    std::string bytes;
    for (std::size_t i = 0; i < n; ++i) bytes += static_cast<char>((i * 37 + 11) & 255);
    const auto enc = base64_encode(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    EXPECT_EQ(enc.size() % 4, 0u);
    EXPECT_EQ(base64_decode(enc), bytes) << n;
  }
  EXPECT_EQ(base64_encode(reinterpret_cast<const unsigned char*>("Man"), 3), "TWFu");
  EXPECT_EQ(base64_encode(reinterpret_cast<const unsigned char*>("Ma"), 2), "TWE=");
  EXPECT_THROW(base64_decode("abc"), std::invalid_argument);
  EXPECT_THROW(base64_decode("ab!d"), std::invalid_argument);
}

msg::FetchQuery sample_query() {
  msg::FetchQuery q;
  q.request_id = "r/1";
  q.run_id = "r";
  q.seq = 1;
  q.sample_id = "img0000_t0";
  q.image = cv::Mat(5, 7, CV_8UC3);
  cv::randu(q.image, 0, 255);
  q.target = {1, 1, 2, 2};
  q.source = {0, 0, 7, 5};
  q.references = {"bring me the cup", "the red cup"};
  q.scene_graph_json = "{\"a\":1}";
  q.capture_time_ns = 99;
  return q;
}

TEST(MsgJson, FetchQueryRoundTripsExactlyAndSummarisesTheImage) {
  const auto q = sample_query();
  const auto back = from_json<msg::FetchQuery>(to_json(q, JsonDetail::kFull));
  EXPECT_EQ(back.request_id, q.request_id);
  EXPECT_EQ(back.references, q.references);
  EXPECT_EQ(back.target, q.target);
  EXPECT_EQ(back.scene_graph_json, q.scene_graph_json);
  EXPECT_EQ(cv::norm(back.image, q.image, cv::NORM_INF), 0.0);
  const auto sum = to_json(q, JsonDetail::kSummary);
  EXPECT_EQ(sum["image"]["bytes"], 5 * 7 * 3);
  EXPECT_FALSE(sum["image"].contains("data"));
}

TEST(MsgJson, InstructionAndFeaturesRoundTrip) {
  msg::Instruction i;
  i.request_id = "r/2";
  i.text = "bring me the cup";
  i.tokens = {"bring", "me", "[SEP]"};
  i.linguistic_attention = Eigen::MatrixXf::Random(3, 4);
  i.visual_attention.height = 2;
  i.visual_attention.width = 3;
  i.visual_attention.values = Eigen::MatrixXf::Random(3, 6);
  i.log_prob = -1.5f;
  const auto bi = from_json<msg::Instruction>(to_json(i, JsonDetail::kFull));
  EXPECT_EQ(bi.tokens, i.tokens);
  EXPECT_EQ(bi.linguistic_attention, i.linguistic_attention);
  EXPECT_EQ(bi.visual_attention.values, i.visual_attention.values);
  EXPECT_EQ(bi.visual_attention.width, 3);
  const auto s = to_json(i, JsonDetail::kSummary);
  EXPECT_EQ(s["linguistic_attention"]["shape"][0], 3);

  msg::EncodedFeatures f;
  f.request_id = "r/3";
  f.image_width = 10;
  f.image_height = 10;
  f.target = {1, 1, 2, 2};
  f.source = {0, 0, 5, 5};
  f.target_feature = Eigen::VectorXf::Random(4);
  f.source_feature = Eigen::VectorXf::Random(4);
  f.x_rel = Eigen::VectorXf::Random(15);
  f.scene.height = 2;
  f.scene.width = 2;
  f.scene.values = Eigen::MatrixXf::Random(4, 4);
  const auto bf = from_json<msg::EncodedFeatures>(to_json(f, JsonDetail::kFull));
  EXPECT_EQ(bf.target_feature, f.target_feature);
  EXPECT_EQ(bf.x_rel, f.x_rel);
  EXPECT_EQ(bf.scene.values, f.scene.values);
}

TEST(MsgJson, SmallMessagesRoundTripAndBadInputNamesTheType) {
  msg::MetricReport r;
  r.run_id = "r";
  r.bleu = {0.5, 0.4, 0.3, 0.2};
  r.cider = 1.25;
  r.referential_success = 0.75;
  r.final_report = true;
  const auto br = from_json<msg::MetricReport>(to_json(r));
  EXPECT_EQ(br.bleu, r.bleu);
  EXPECT_EQ(br.referential_success, r.referential_success);
  EXPECT_TRUE(br.final_report);

  msg::ComponentStatus st;
  st.kind = msg::ComponentKind::kDecoder;
  st.instance_id = "decoder#2";
  st.state = msg::ComponentState::kIdle;
  const auto bs = from_json<msg::ComponentStatus>(to_json(st));
  EXPECT_EQ(bs.kind, st.kind);
  EXPECT_EQ(bs.state, st.state);

  msg::RunControl rc;
  rc.run_id = "r";
  rc.kind = msg::RunControlKind::kEnd;
  rc.query_count = 12;
  const auto brc = from_json<msg::RunControl>(to_json(rc));
  EXPECT_EQ(brc.kind, rc.kind);
  EXPECT_EQ(brc.query_count, 12u);

  try {
    from_json<msg::RunControl>(nlohmann::json{{"run_id", "x"}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RunControl"), std::string::npos);
  }
}

}  // namespace
}  // namespace aben::component
