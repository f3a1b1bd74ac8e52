// aben-inspect record --mcap against real traffic (a pipeline run on the native topics, and
// ROS-face samples this test writes), read back with readers no one here wrote: Foxglove's
// @mcap/core, @foxglove/rosmsg + rosmsg2-serialization and omgidl-parser + omgidl-serialization
// from npm (js/read_mcap.js); and play of the recording republishing to readers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <set>

#include "aben/dds/dds.hpp"
#include "aben/dds/serialized.hpp"
#include "aben/mcap/reader.hpp"
#include "aben/msg/ros.hpp"
#include "pipeline/pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

// What Foxglove's readers make of an MCAP file (js/read_mcap.js).
json read_with_foxglove(const std::filesystem::path& file, const std::filesystem::path& dir) {
  Child node({ABEN_NODE, std::string(ABEN_MCAP_JS_DIR) + "/read_mcap.js", file.string()},
             (dir / "node").string());
  const auto rc = node.wait_for(120s);
  const std::string out = node.out();
  EXPECT_EQ(rc, 0) << out << node.describe();
  return json::parse(out.substr(0, out.find('\n')));
}

const json* channel_named(const json& report, const std::string& topic) {
  for (const auto& c : report.at("channels"))
    if (c.at("topic") == topic) return &c;
  return nullptr;
}

std::vector<json> messages_on(const json& report, const std::string& topic) {
  std::vector<json> out;
  for (const auto& m : report.at("messages"))
    if (m.at("topic") == topic) out.push_back(m);
  return out;
}

// ROS-face samples as a ROS 2 node sends them, written with the generated (rosidl-named) types.
msg::ros::Header header_at(std::int32_t sec, std::uint32_t nanosec, const std::string& frame) {
  return msg::ros::Header{msg::ros::Time{sec, nanosec}, frame};
}
msg::ros::FetchInstruction ros_instruction(int i) {
  msg::ros::FetchInstruction m;
  m.header =
      header_at(1700000000 + i, 250000000u + static_cast<std::uint32_t>(i), "camera_" + std::to_string(i));
  m.query_id = "mcap-q" + std::to_string(i);
  m.instruction = "bring me the blue glass number " + std::to_string(i);
  m.log_probability = -1.5f - static_cast<float>(i);
  m.model_id = "aben-cpu.ckpt@1234";
  return m;
}
msg::ros::FetchQuery ros_query(int i) {
  msg::ros::FetchQuery m;
  m.header = header_at(1700000100 + i, 7u, "camera_optical");
  m.query_id = "mcap-q" + std::to_string(i);
  m.image.header = m.header;
  m.image.height = 3;
  m.image.width = 4;
  m.image.encoding = "rgb8";
  m.image.step = 12;
  for (int k = 0; k < 36; ++k) m.image.data.push_back(static_cast<std::uint8_t>(k + i));
  m.target = {1, 0, 2, 2, false};
  m.source = {0, 0, 3, 4, false};
  return m;
}
msg::ros::DiagnosticArray ros_diagnostics() {
  msg::ros::DiagnosticArray m;
  m.header = header_at(1700000200, 0, "");
  msg::ros::DiagnosticStatus st;
  st.level = msg::ros::DiagnosticLevel::kWarn;
  st.name = "aben: mcap test";
  st.message = "recorded";
  st.hardware_id = "mcap-test";
  st.values = {{"queries", "2"}, {"window", "32"}};
  m.status.push_back(st);
  return m;
}

// A ROS 2 node of the test on a domain of its own (--ros-domain): the ROS face has no partitions,
// so other tests' ROS traffic stays out of the recording.
struct RosNode {
  explicit RosNode(int domain_id)
      : domain(domain_id),
        p(static_cast<dds_domainid_t>(domain_id)),
        query_topic(p),
        instruction_topic(p),
        diagnostics_topic(p),
        queries(p, query_topic, dds::writer_qos(dds::topics::kRosFetchQuery)),
        instructions(p, instruction_topic, dds::writer_qos(dds::topics::kRosFetchInstruction)),
        diagnostics(p, diagnostics_topic, dds::writer_qos(dds::topics::kRosDiagnostics)) {}
  int domain;
  dds::Participant p;
  dds::Topic<msg::ros::FetchQuery> query_topic;
  dds::Topic<msg::ros::FetchInstruction> instruction_topic;
  dds::Topic<msg::ros::DiagnosticArray> diagnostics_topic;
  dds::Writer<msg::ros::FetchQuery> queries;
  dds::Writer<msg::ros::FetchInstruction> instructions;
  dds::Writer<msg::ros::DiagnosticArray> diagnostics;
};

// 200..231: free of aben-gateway's test domains (100..199); `slot` keeps two tests apart.
int own_ros_domain(int slot) { return 200 + slot + 2 * static_cast<int>(::getpid() % 16); }

class McapRecordTest : public PipelineTest {
 protected:
  Child& start_mcap_record(const std::filesystem::path& file, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{"--log-level", "info", "record", "--mcap", file.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    Child& rec = start("aben-inspect", a, "record");
    EXPECT_TRUE(rec.wait_for_log("recording", 30s)) << rec.describe();
    std::this_thread::sleep_for(1500ms);  // its readers matched before anything is written
    return rec;
  }
};

TEST_F(McapRecordTest, FoxglovesReadersDecodeARecordedPipelineRun) {
  const auto file = dir_ / "run.mcap";
  RosNode ros(own_ros_domain(0));
  Child& rec = start_mcap_record(file, {"--ros-domain", std::to_string(ros.domain)});
  ASSERT_TRUE(ros.instructions.wait_for_readers(1, 10s));
  ASSERT_TRUE(ros.queries.wait_for_readers(1, 10s));
  ASSERT_TRUE(ros.diagnostics.wait_for_readers(1, 10s));
  for (int i = 0; i < 2; ++i) {
    ros.queries.write(ros_query(i));
    ros.instructions.write(ros_instruction(i));
  }
  ros.diagnostics.write(ros_diagnostics());
  start_metrics();
  start_encoder("encoder#1");
  start_decoder("decoder#1");
  Child& capture = start_capture("foxglove", "train", 3, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(children_.at(1)->wait_for(120s), 0) << children_.at(1)->describe();  // metrics: the final report
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(rec.stop(), 0) << rec.describe();
  const auto recorded = summary_fields(rec.out(), "recorded");

  const json report = read_with_foxglove(file, dir_);
  EXPECT_TRUE(report.at("errors").empty()) << report.at("errors").dump(2);
  EXPECT_EQ(report.at("header").at("profile"), "ros2");

  // The summary as @mcap/core's indexed reader sees it: statistics that count what it reads.
  const json& stats = report.at("statistics");
  const auto& messages = report.at("messages");
  EXPECT_EQ(stats.at("messageCount").get<std::size_t>(), messages.size());
  EXPECT_EQ(std::to_string(messages.size()), recorded.at("recorded"));
  EXPECT_GE(stats.at("chunkCount").get<int>(), 1);
  EXPECT_EQ(report.at("chunkIndexes"), stats.at("chunkCount"));
  for (const int opcode : {0x03, 0x04, 0x08, 0x0B})  // Schema, Channel, Chunk Index, Statistics groups
    EXPECT_NE(
        std::find(report.at("summaryOffsetOpcodes").begin(), report.at("summaryOffsetOpcodes").end(), opcode),
        report.at("summaryOffsetOpcodes").end())
        << opcode;
  for (const auto& c : report.at("channels")) {
    const auto n = messages_on(report, c.at("topic")).size();
    EXPECT_EQ(stats.at("channelMessageCounts").at(std::to_string(c.at("id").get<int>())).get<std::size_t>(),
              n)
        << c.at("topic");
  }
  std::string last_log = "0";
  for (const auto& m : messages) {  // in log_time order, each published before it was logged
    EXPECT_LE(std::stoull(m.at("publishTime").get<std::string>()),
              std::stoull(m.at("logTime").get<std::string>()));
    EXPECT_GE(std::stoull(m.at("logTime").get<std::string>()), std::stoull(last_log));
    last_log = m.at("logTime");
  }
  EXPECT_TRUE(report.at("streamDone").get<bool>());
  EXPECT_EQ(report.at("streamRecords").at("Message").get<std::size_t>(), messages.size());

  // Native topics: omgidl schemas named by the IDL type, the XCDR2 bytes decoded by Foxglove.
  for (const auto& row : dds::topics::kAll) {
    const json* c = channel_named(report, std::string(row.name));
    ASSERT_NE(c, nullptr) << row.name;
    EXPECT_EQ(c->at("schemaEncoding"), "omgidl");
    EXPECT_EQ(c->at("schemaName"), std::string(row.type));
    EXPECT_EQ(c->at("messageEncoding"), "cdr");
    EXPECT_EQ(c->at("metadata").at("partition"), partition_);
    EXPECT_NE(c->at("metadata").at("offered_qos_profiles").get<std::string>().find("reliability: 1"),
              std::string::npos);
  }
  // Foxglove's omgidl decoder (@foxglove/omgidl-serialization 1.0.3) does not expect the DHEADER
  // that XCDR2 puts before a sequence<string> (XTypes 1.3, 7.4.3.5.3; Cyclone writes it), so it
  // misreads aben/fetch_query (references) and aben/instruction (tokens); every other native
  // channel decodes. Those two are checked here with Cyclone's own decoding of the recorded bytes.
  const std::set<std::string> foxglove_cannot_decode{"aben/fetch_query", "aben/instruction"};
  for (const auto& m : messages) {
    EXPECT_TRUE(!m.contains("decodeError") || foxglove_cannot_decode.count(m.at("topic"))) << m.dump();
  }
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> bytes_of;  // topic -> message bytes
  mcap::Reader ours(file);
  ours.for_each_message([&](const mcap::MessageView& m) {
    bytes_of[m.channel.topic].emplace_back(m.data.begin(), m.data.end());
    return true;
  });
  ASSERT_EQ(bytes_of["aben/fetch_query"].size(), 3u);
  std::set<std::uint64_t> seqs;
  for (const auto& cdr : bytes_of["aben/fetch_query"]) {
    EXPECT_EQ(dds::xcdr_version_of(cdr), 2);
    const dds::DecodedSample raw(dds::RawTraits<aben_FetchQuery>::descriptor(), cdr);
    const msg::FetchQuery q = dds::from_msg(*static_cast<const aben_FetchQuery*>(raw.get()));
    EXPECT_EQ(q.run_id, "foxglove");
    EXPECT_EQ(q.request_id, "foxglove/" + std::to_string(q.seq));
    EXPECT_FALSE(q.references.empty());
    seqs.insert(q.seq);
  }
  EXPECT_EQ(seqs, (std::set<std::uint64_t>{0, 1, 2}));
  ASSERT_EQ(bytes_of["aben/instruction"].size(), 3u);
  for (const auto& cdr : bytes_of["aben/instruction"]) {
    const dds::DecodedSample raw(dds::RawTraits<aben_Instruction>::descriptor(), cdr);
    const msg::Instruction i = dds::from_msg(*static_cast<const aben_Instruction*>(raw.get()));
    EXPECT_EQ(i.run_id, "foxglove");
    EXPECT_FALSE(i.text.empty());
  }
  const auto features = messages_on(report, "aben/encoded_features");
  ASSERT_EQ(features.size(), 3u);
  for (const auto& f : features) {
    const json& d = f.at("decoded");
    EXPECT_EQ(d.at("run_id"), "foxglove");
    EXPECT_EQ(d.at("request_id"), "foxglove/" + d.at("seq").get<std::string>());
    EXPECT_EQ(d.at("x_rel").at("length"), 15);
    EXPECT_EQ(d.at("worker_id"), "encoder#1");
  }
  std::set<int> kinds;
  for (const auto& r : messages_on(report, "aben/run_control"))
    if (r.at("decoded").at("run_id") == "foxglove") kinds.insert(r.at("decoded").at("kind").get<int>());
  EXPECT_EQ(kinds, (std::set<int>{0, 1}));  // RUN_START, RUN_END
  // The ROS face: ROS names, ros2msg schemas as rosbag2 writes them, XCDR1 decoded by
  // @foxglove/rosmsg2-serialization to the last byte.
  const std::map<std::string, std::string> ros_types{
      {"/aben/fetch_query", "aben_msgs/msg/FetchQuery"},
      {"/aben/fetch_instruction", "aben_msgs/msg/FetchInstruction"},
      {"/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"}};
  for (const auto& [topic, type] : ros_types) {
    const json* c = channel_named(report, topic);
    ASSERT_NE(c, nullptr) << topic;
    EXPECT_EQ(c->at("schemaEncoding"), "ros2msg");
    EXPECT_EQ(c->at("schemaName"), type);
    EXPECT_EQ(c->at("messageEncoding"), "cdr");
    EXPECT_EQ(c->at("metadata")
                  .at("offered_qos_profiles")
                  .get<std::string>()
                  .rfind("- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n", 0),
              0u)
        << c->dump();
    for (const auto& m : messages_on(report, topic)) {
      EXPECT_FALSE(m.contains("decodeError")) << m.dump();
      // Every byte read but the padding the encapsulation header declares (Cyclone pads to 4).
      EXPECT_EQ(m.at("unreadBytes"), m.at("declaredPadding")) << m.dump();
    }
  }
  const auto ros_instructions = messages_on(report, "/aben/fetch_instruction");
  ASSERT_EQ(ros_instructions.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const json& d = ros_instructions[static_cast<std::size_t>(i)].at("decoded");
    const auto want = ros_instruction(i);
    EXPECT_EQ(d.at("query_id"), want.query_id);
    EXPECT_EQ(d.at("instruction"), want.instruction);
    EXPECT_EQ(d.at("model_id"), want.model_id);
    EXPECT_FLOAT_EQ(d.at("log_probability").get<float>(), want.log_probability);
    EXPECT_EQ(d.at("header").at("stamp").at("sec"), want.header.stamp.sec);
    EXPECT_EQ(d.at("header").at("stamp").at("nanosec"), want.header.stamp.nanosec);
    EXPECT_EQ(d.at("header").at("frame_id"), want.header.frame_id);
  }
  const auto ros_queries = messages_on(report, "/aben/fetch_query");
  ASSERT_EQ(ros_queries.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const json& d = ros_queries[static_cast<std::size_t>(i)].at("decoded");
    const auto want = ros_query(i);
    EXPECT_EQ(d.at("query_id"), want.query_id);
    EXPECT_EQ(d.at("header").at("frame_id"), "camera_optical");
    EXPECT_EQ(d.at("image").at("encoding"), "rgb8");
    EXPECT_EQ(d.at("image").at("width"), 4);
    EXPECT_EQ(d.at("image").at("step"), 12);
    EXPECT_EQ(d.at("image").at("data").at("length"), 36);
    EXPECT_EQ(d.at("image").at("data").at("head").at(1), 1 + i);
    EXPECT_EQ(d.at("target").at("x_offset"), 1);
    EXPECT_EQ(d.at("source").at("width"), 4);
    EXPECT_EQ(d.at("source").at("do_rectify"), false);
  }
  const auto diagnostics = messages_on(report, "/diagnostics");
  ASSERT_EQ(diagnostics.size(), 1u);
  const json& status = diagnostics[0].at("decoded").at("status").at(0);
  EXPECT_EQ(status.at("level"), 1);
  EXPECT_EQ(status.at("hardware_id"), "mcap-test");
  EXPECT_EQ(status.at("values").at(1).at("value"), "32");

  const auto statuses = messages_on(report, "aben/component_status");
  ASSERT_FALSE(statuses.empty());
  EXPECT_TRUE(statuses.front().at("decoded").contains("instance_id")) << statuses.front().dump();
  const auto reports = messages_on(report, "aben/metric_report");
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.back().at("decoded").at("run_id"), "foxglove");
  EXPECT_TRUE(reports.back().at("decoded").at("final_report").get<bool>());
}

// A run of queries without a pipeline behind it and ROS-face instructions, recorded to MCAP, then
// played into another partition: readers there (and on the ROS domain) receive every sample,
// valid, with the recorded spacing.
TEST_F(McapRecordTest, PlayRepublishesTheRecordingWithItsTiming) {
  const auto file = dir_ / "queries.mcap";
  RosNode ros(own_ros_domain(1));
  const std::string ros_domain = std::to_string(ros.domain);
  Child& rec = start_mcap_record(
      file,
      {"--topics", "aben/fetch_query,aben/run_control,/aben/fetch_instruction", "--ros-domain", ros_domain});
  ASSERT_TRUE(ros.instructions.wait_for_readers(1, 10s));
  for (int i = 0; i < 2; ++i) ros.instructions.write(ros_instruction(i));
  Child& capture =
      start_capture("replay", "train", 5, "", {"--wait-readers", "1", "--rate", "5", "--window", "0"});
  ASSERT_EQ(capture.wait_for(60s), 0) << capture.describe();
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(rec.stop(), 0) << rec.describe();
  EXPECT_NE(rec.out().find("recorded=9"), std::string::npos) << rec.out();  // 5 queries, start, end, 2 ROS
  mcap::Reader recording(file);
  ASSERT_TRUE(recording.statistics());
  const double span_s = static_cast<double>(recording.statistics()->message_end_time -
                                            recording.statistics()->message_start_time) /
                        1e9;
  EXPECT_GT(span_s, 0.5);  // 5 queries at 5 Hz

  const std::string other = partition_ + "-play";
  dds::Participant p(0);  // DDS_DOMAIN_DEFAULT would join the process's first domain: the ROS node's
  dds::Topic<msg::FetchQuery> query_topic(p);
  dds::Reader<msg::FetchQuery> queries(p, query_topic, dds::reader_qos(dds::topics::kFetchQuery), {other});
  dds::Topic<msg::RunControl> marker_topic(p);
  dds::Reader<msg::RunControl> markers(p, marker_topic, dds::reader_qos(dds::topics::kRunControl), {other});
  dds::Reader<msg::ros::FetchInstruction> instructions(ros.p, ros.instruction_topic,
                                                       dds::reader_qos(dds::topics::kRosFetchInstruction));
  const auto started = std::chrono::steady_clock::now();
  Child play({bin("aben-inspect"), "--partition", other, "--ros-domain", ros_domain, "play", file.string(),
              "--wait-readers", "aben/fetch_query=1,aben/run_control=1,/aben/fetch_instruction=1"},
             (dir_ / "play").string());
  ASSERT_EQ(play.wait_for(60s), 0) << play.describe();
  const double played_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_NE(play.out().find("played=9"), std::string::npos) << play.out() << play.describe();
  EXPECT_GE(played_s, 0.9 * span_s) << "play keeps the recorded spacing";

  std::set<std::uint64_t> seqs;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  std::vector<msg::RunControl> got_markers;
  std::vector<msg::ros::FetchInstruction> got_instructions;
  while ((seqs.size() < 5 || got_markers.size() < 2 || got_instructions.size() < 2) &&
         std::chrono::steady_clock::now() < deadline) {
    instructions.take_all([&](msg::ros::FetchInstruction&& m) { got_instructions.push_back(std::move(m)); },
                          [](const std::string& reason) { ADD_FAILURE() << reason; });
    queries.take_all(
        [&](msg::FetchQuery&& q) {
          EXPECT_EQ(q.run_id, "replay");
          EXPECT_FALSE(q.image.empty());
          seqs.insert(q.seq);
        },
        [](const std::string& reason) { ADD_FAILURE() << reason; });
    markers.take_all([&](msg::RunControl&& m) { got_markers.push_back(std::move(m)); },
                     [](const std::string& reason) { ADD_FAILURE() << reason; });
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(seqs, (std::set<std::uint64_t>{0, 1, 2, 3, 4}));
  ASSERT_EQ(got_markers.size(), 2u);
  EXPECT_EQ(got_markers[0].kind, msg::RunControlKind::kStart);
  EXPECT_EQ(got_markers[1].kind, msg::RunControlKind::kEnd);
  EXPECT_EQ(got_markers[1].query_count, 5u);
  ASSERT_EQ(got_instructions.size(), 2u);  // the ROS face, back on its ROS domain
  for (int i = 0; i < 2; ++i) {
    const auto want = ros_instruction(i);
    const auto& got = got_instructions[static_cast<std::size_t>(i)];
    EXPECT_EQ(got.query_id, want.query_id);
    EXPECT_EQ(got.instruction, want.instruction);
    EXPECT_EQ(got.header.stamp.sec, want.header.stamp.sec);
    EXPECT_EQ(got.header.stamp.nanosec, want.header.stamp.nanosec);
    EXPECT_EQ(got.header.frame_id, want.header.frame_id);
    EXPECT_EQ(got.log_probability, want.log_probability);
  }
}

// A damaged recording is refused by play with the reason and the byte where it is.
TEST_F(McapRecordTest, PlayRefusesACorruptRecordingSayingWhatAndWhere) {
  const auto file = dir_ / "empty.mcap";
  Child& rec = start_mcap_record(file, {"--topics", "aben/run_control"});
  ASSERT_EQ(rec.stop(), 0) << rec.describe();
  std::string bytes = read_file(file.string());
  ASSERT_GT(bytes.size(), 100u);
  {
    std::ofstream cut(dir_ / "cut.mcap", std::ios::binary);
    cut << bytes.substr(0, bytes.size() - 20);
  }
  Child play({bin("aben-inspect"), "play", (dir_ / "cut.mcap").string()}, (dir_ / "play").string());
  ASSERT_EQ(play.wait_for(30s), 1) << play.describe();
  EXPECT_NE(play.err().find("cut.mcap: the file ends at byte " + std::to_string(bytes.size() - 20)),
            std::string::npos)
      << play.err();
  EXPECT_NE(play.err().find("truncated"), std::string::npos) << play.err();
}

}  // namespace
}  // namespace aben::pipeline_test
