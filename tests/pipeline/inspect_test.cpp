// aben-inspect against the real processes: list shows every aben topic with its type,
// echo prints samples, record + play carry a run to another partition where it completes.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "aben/dds/dds.hpp"
#include "aben/msg/ros.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

TEST_F(PipelineTest, InspectListShowsEveryAbenTopicWithItsType) {
  start_metrics();
  start_encoder("encoder#1");
  start_decoder("decoder#1");
  Child& capture = start_capture("listed", "train", 0, "encoder,decoder,metrics", {"--rate", "2"});
  ASSERT_TRUE(capture.wait_for_log("run 'listed'", 60s)) << capture.describe();
  Child list({bin("aben-inspect"), "list", "--json", "--wait", "2"}, (dir_ / "list").string());
  ASSERT_EQ(list.wait_for(60s), 0) << list.describe();
  const json topics = json::parse(list.out());
  const std::map<std::string, std::string> want = {
      {"aben/fetch_query", "aben::FetchQuery"},           {"aben/encoded_features", "aben::EncodedFeatures"},
      {"aben/instruction", "aben::Instruction"},          {"aben/metric_report", "aben::MetricReport"},
      {"aben/component_status", "aben::ComponentStatus"}, {"aben/run_control", "aben::RunControl"}};
  for (const auto& [name, type] : want) {
    const json* found = nullptr;
    for (const auto& t : topics)
      if (t.at("topic") == name && std::find(t.at("partitions").begin(), t.at("partitions").end(),
                                             partition_) != t.at("partitions").end())
        found = &t;
    ASSERT_NE(found, nullptr) << name << " missing in\n" << list.out();
    EXPECT_EQ(found->at("type"), type);
    EXPECT_GE(found->at("writers").get<int>(), 1) << name;
    EXPECT_FALSE(found->at("hosts").empty());
    EXPECT_FALSE(found->at("qos").empty());
  }
  // The table form names them too.
  Child table({bin("aben-inspect"), "list", "--wait", "1.5"}, (dir_ / "table").string());
  ASSERT_EQ(table.wait_for(60s), 0);
  EXPECT_NE(table.out().find("aben/fetch_query  [aben::FetchQuery]"), std::string::npos) << table.out();
  // hz: the heartbeats of the five processes, about 5 Hz in all.
  Child hz({bin("aben-inspect"), "--partition", partition_, "hz", "aben/component_status", "--duration", "3"},
           (dir_ / "hz").string());
  ASSERT_EQ(hz.wait_for(60s), 0) << hz.describe();
  const auto f = summary_fields(hz.out(), "samples");
  EXPECT_GE(std::stoi(f.at("samples")), 5) << hz.out();
  EXPECT_GT(std::stod(f.at("rate_hz")), 1.0) << hz.out();
  EXPECT_NE(hz.out().find("aben/component_status: rate"), std::string::npos);
  capture.stop();
}

// Once lost a run marker about 1 run in 4, while aben/run_control was volatile (see
// dds::QosProfile::kRunMarkers).
TEST_F(PipelineTest, InspectEchoRecordAndPlayCarryARunToAnotherPartition) {
  // Record the queries and run markers of a run that has no pipeline behind it ...
  const auto file = (dir_ / "run.jsonl").string();
  Child rec({bin("aben-inspect"), "--partition", partition_, "record", file, "--topics",
             "aben/fetch_query,aben/run_control"},
            (dir_ / "record").string());
  Child echo({bin("aben-inspect"), "--partition", partition_, "echo", "aben/run_control", "-n", "1",
              "--timeout", "60"},
             (dir_ / "echo").string());
  std::this_thread::sleep_for(1500ms);  // both subscribed and matched before the run starts
  Child& capture = start_capture("rec", "train", 5, "", {"--wait-readers", "1"});
  ASSERT_EQ(capture.wait_for(60s), 0) << capture.describe();
  ASSERT_EQ(echo.wait_for(30s), 0) << echo.describe();
  const auto first = json::parse(echo.out().substr(0, echo.out().find('\n')));
  EXPECT_EQ(first.at("run_id"), "rec");
  EXPECT_TRUE(first.at("kind") == "start" || first.at("kind") == "end") << first.dump();
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(rec.stop(), 0) << rec.describe();
  EXPECT_NE(rec.out().find("recorded=7"), std::string::npos) << rec.out();  // 5 queries + start + end

  // ... and play it into a partition where the pipeline runs: the run completes there.
  const std::string other = partition_ + "-play";
  const std::vector<std::string> p{"--partition", other};
  auto with = [&](std::vector<std::string> a, std::vector<std::string> b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  children_.push_back(std::make_unique<Child>(
      with({bin("aben-metrics"), "--out", (dir_ / "played").string(), "--runs", "1", "--threads", "1"}, p),
      (dir_ / "metrics-play").string()));
  Child& metrics = *children_.back();
  children_.push_back(std::make_unique<Child>(
      with({bin("aben-encoder"), "--backbone", backbone_.string()}, p), (dir_ / "encoder-play").string()));
  children_.push_back(std::make_unique<Child>(with({bin("aben-decoder"), "--model", model_.string()}, p),
                                              (dir_ / "decoder-play").string()));
  Child play(with({bin("aben-inspect"), "play", file, "--speed", "0", "--wait-readers",
                   "aben/fetch_query=2,aben/run_control=1"},
                  p),
             (dir_ / "play").string());
  ASSERT_EQ(play.wait_for(60s), 0) << play.describe();
  EXPECT_NE(play.out().find("played=7"), std::string::npos) << play.out();
  ASSERT_EQ(metrics.wait_for(60s), 0) << metrics.describe();
  EXPECT_NE(metrics.out().find("run rec (5 of 5 queries"), std::string::npos) << metrics.out();
}

// The ROS face by its ROS names: a ROS 2 node's instructions (written here with the rosidl-named
// types, on a ROS domain of the test's own) in list, echo and hz.
TEST_F(PipelineTest, InspectShowsTheRosFaceByItsRosNames) {
  const int ros_domain = 232 - static_cast<int>(::getpid() % 8);  // 225..232: no other test's
  const std::string d = std::to_string(ros_domain);
  dds::Participant p(static_cast<dds_domainid_t>(ros_domain));
  dds::Topic<msg::ros::FetchInstruction> topic(p);
  dds::Writer<msg::ros::FetchInstruction> writer(p, topic,
                                                 dds::writer_qos(dds::topics::kRosFetchInstruction));
  std::atomic<bool> done{false};
  std::thread publisher([&] {  // 20 Hz until the test is done
    for (int i = 0; !done; ++i) {
      msg::ros::FetchInstruction m;
      m.header.stamp = msg::ros::time_from_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                  std::chrono::system_clock::now().time_since_epoch())
                                                  .count());
      m.header.frame_id = "camera";
      m.query_id = "ros-q" + std::to_string(i);
      m.instruction = "bring me the cup";
      writer.write(m);
      std::this_thread::sleep_for(50ms);
    }
  });
  struct Join {
    std::atomic<bool>& done;
    std::thread& t;
    ~Join() {
      done = true;
      t.join();
    }
  } join{done, publisher};

  Child list({bin("aben-inspect"), "--ros-domain", d, "list", "--json", "--wait", "2"},
             (dir_ / "list").string());
  ASSERT_EQ(list.wait_for(60s), 0) << list.describe();
  const json topics = json::parse(list.out());
  const json* found = nullptr;
  for (const auto& t : topics)
    if (t.at("topic") == "/aben/fetch_instruction") found = &t;
  ASSERT_NE(found, nullptr) << list.out();
  EXPECT_EQ(found->at("dds_topic"), "rt/aben/fetch_instruction");
  EXPECT_EQ(found->at("type"), "aben_msgs::msg::dds_::FetchInstruction_");
  EXPECT_GE(found->at("writers").get<int>(), 1);

  Child echo({bin("aben-inspect"), "--ros-domain", d, "echo", "/aben/fetch_instruction", "-n", "2",
              "--timeout", "30"},
             (dir_ / "echo").string());
  ASSERT_EQ(echo.wait_for(60s), 0) << echo.describe();
  const json first = json::parse(echo.out().substr(0, echo.out().find('\n')));
  EXPECT_EQ(first.at("query_id").get<std::string>().rfind("ros-q", 0), 0u) << first.dump();
  EXPECT_EQ(first.at("header").at("frame_id"), "camera");
  EXPECT_EQ(first.at("instruction"), "bring me the cup");

  Child hz({bin("aben-inspect"), "--ros-domain", d, "hz", "rt/aben/fetch_instruction", "--duration", "2"},
           (dir_ / "hz").string());
  ASSERT_EQ(hz.wait_for(60s), 0) << hz.describe();
  const auto f = summary_fields(hz.out(), "samples");
  EXPECT_GE(std::stoi(f.at("samples")), 10) << hz.out();
  EXPECT_GT(std::stod(f.at("rate_hz")), 5.0) << hz.out();
}

}  // namespace
}  // namespace aben::pipeline_test
