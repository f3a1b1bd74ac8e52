// Writer<T> -> Reader<T> in one process: every message type through real Cyclone
// serialization, partitions, and malformed raw samples rejected without stopping the reader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "aben/dds/dds.hpp"
#include "sample_messages.hpp"

namespace aben::dds {
namespace {

using namespace std::chrono_literals;

// A partition of this test process only, so concurrent test runs never see each other.
std::string own_partition(const std::string& tag) {
  return "pubsub-" + tag + "-" + std::to_string(::getpid());
}

// Waits on the reader's data condition until `count` samples (valid or rejected) arrived.
template <typename T>
Taken<T> take_n(const Participant& p, Reader<T>& reader, std::size_t count,
                std::chrono::nanoseconds timeout) {
  WaitSet ws(p);
  ws.attach(reader.data_condition(), 1);
  Taken<T> all;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (all.samples.size() + all.rejected.size() < count && std::chrono::steady_clock::now() < deadline) {
    ws.wait(deadline - std::chrono::steady_clock::now());
    auto got = reader.take();
    for (auto& s : got.samples) all.samples.push_back(std::move(s));
    for (auto& r : got.rejected) all.rejected.push_back(std::move(r));
  }
  return all;
}

// A reliable keep-all writer and reader of T's topic on a partition of their own.
template <typename T>
struct Loopback {
  explicit Loopback(const std::string& tag)
      : topic(p),
        writer(p, topic, qos_reliable_keep_all(), {own_partition(tag)}),
        reader(p, topic, qos_reliable_keep_all(), {own_partition(tag)}) {}
  Taken<T> take(std::size_t count) { return take_n(p, reader, count, 10s); }

  Participant p;
  Topic<T> topic;
  Writer<T> writer;
  Reader<T> reader;
};

template <typename T>
void round_trip(const std::vector<T>& values, const std::string& tag) {
  Loopback<T> loop(tag);
  ASSERT_TRUE(loop.writer.wait_for_readers(1, 5s));
  for (const auto& v : values) loop.writer.write(v);
  auto got = loop.take(values.size());
  EXPECT_TRUE(got.rejected.empty());
  ASSERT_EQ(got.samples.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) test::expect_same(values[i], got.samples[i]);
}

TEST(PubSub, FetchQueryRoundTripWith640x480Images) {
  round_trip(std::vector{test::make_query(0, 640, 480), test::make_query(1, 640, 480), test::make_query(2)},
             "query");
}
TEST(PubSub, EncodedFeaturesRoundTrip) {
  round_trip(std::vector{test::make_features(0), test::make_features(1)}, "features");
}
TEST(PubSub, InstructionRoundTrip) { round_trip(std::vector{test::make_instruction(0)}, "instruction"); }
TEST(PubSub, MetricReportRoundTrip) {
  round_trip(std::vector{test::make_report(false), test::make_report(true)}, "report");
}
TEST(PubSub, ComponentStatusRoundTrip) { round_trip(std::vector{test::make_status()}, "status"); }
TEST(PubSub, RunControlRoundTrip) {
  round_trip(std::vector{test::make_run_control(msg::RunControlKind::kStart),
                         test::make_run_control(msg::RunControlKind::kEnd)},
             "run");
}

TEST(PubSub, MalformedRawSampleIsRejectedAndTheNextOneArrives) {
  Loopback<msg::FetchQuery> loop("malformed");
  auto& writer = loop.writer;
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  auto bad = to_msg(test::make_query(1));
  std::vector<unsigned char> bytes(100, 1);
  set_bytes(bad->image.data, bytes.data(), bytes.size());
  writer.write_raw(*bad);
  auto nan_box = to_msg(test::make_query(2));
  nan_box->source.x = std::nanf("");
  writer.write_raw(*nan_box);
  writer.write(test::make_query(3));
  auto got = loop.take(3);
  ASSERT_EQ(got.rejected.size(), 2u);
  EXPECT_NE(got.rejected[0].find("FetchQuery.image.data"), std::string::npos) << got.rejected[0];
  EXPECT_NE(got.rejected[0].find("run-a/1"), std::string::npos) << got.rejected[0];
  EXPECT_NE(got.rejected[1].find("FetchQuery.source"), std::string::npos) << got.rejected[1];
  ASSERT_EQ(got.samples.size(), 1u);
  EXPECT_EQ(got.samples[0].seq, 3u);
}

TEST(PubSub, WriteAndUnregisterDeliversEverySample) {
  Loopback<msg::Instruction> loop("unregister");
  ASSERT_TRUE(loop.writer.wait_for_readers(1, 5s));
  for (std::uint64_t i = 0; i < 5; ++i) loop.writer.write_and_unregister(test::make_instruction(i));
  auto got = loop.take(5);
  ASSERT_EQ(got.samples.size(), 5u);
  for (std::uint64_t i = 0; i < 5; ++i) EXPECT_EQ(got.samples[i].seq, i);
  EXPECT_TRUE(loop.reader.take().samples.empty());  // only the unregister notifications were left
}

TEST(PubSub, WriterRefusesMalformedDomainValue) {
  Participant p;
  Topic<msg::EncodedFeatures> topic(p);
  Writer<msg::EncodedFeatures> writer(p, topic, qos_reliable_keep_all(), {own_partition("refuse")});
  auto f = test::make_features(0);
  f.x_rel.resize(3);
  test::expect_rejected([&] { writer.write(f); }, "EncodedFeatures.x_rel");
}

TEST(PubSub, OtherPartitionReceivesNothing) {
  Participant p;
  Topic<msg::RunControl> topic(p);
  Writer<msg::RunControl> writer(p, topic, qos_reliable_keep_all(), {own_partition("a")});
  Reader<msg::RunControl> same(p, topic, qos_reliable_keep_all(), {own_partition("a")});
  Reader<msg::RunControl> other(p, topic, qos_reliable_keep_all(), {own_partition("b")});
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  EXPECT_EQ(other.matched_writers(), 0u);
  writer.write(test::make_run_control(msg::RunControlKind::kEnd));
  EXPECT_EQ(take_n(p, same, 1, 5s).samples.size(), 1u);
  EXPECT_TRUE(take_n(p, other, 1, 200ms).samples.empty());
}

TEST(PubSub, TransientLocalReachesLateJoiner) {
  Participant p;
  Topic<msg::ComponentStatus> topic(p, topics::kComponentStatus.name, qos_transient_local());
  const std::vector<std::string> part{own_partition("late")};
  Writer<msg::ComponentStatus> writer(p, topic, qos_transient_local(), part);
  auto s = test::make_status();
  writer.write(s);
  s.processed_count += 1;
  writer.write(s);  // keep last 1 per instance: only this one is kept
  Reader<msg::ComponentStatus> late(p, topic, qos_transient_local(), part);
  auto got = take_n(p, late, 1, 5s);
  ASSERT_EQ(got.samples.size(), 1u);
  EXPECT_EQ(got.samples[0].processed_count, s.processed_count);
}

}  // namespace
}  // namespace aben::dds
