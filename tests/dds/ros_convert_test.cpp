// The ROS 2 face's converters (ros_convert.cpp): round trips of the rosidl-named types, bounds
// on what a peer sends, and the wire form ROS 2 expects: plain CDR (XCDR1), which rmw_cyclonedds
// and Fast DDS read.
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "aben/dds/dds.hpp"
#include "aben/msg/bounds.hpp"

namespace aben::dds {
namespace {

msg::ros::FetchInstruction make_ros_instruction() {
  msg::ros::FetchInstruction i;
  i.header.stamp = {5, 6};
  i.header.frame_id = "cam";
  i.query_id = "q-1";
  i.instruction = "bring me the red cup";
  i.log_probability = -3.25f;
  i.model_id = "aben-cpu@1";
  return i;
}

msg::ros::FetchQuery make_ros_query() {
  msg::ros::FetchQuery q;
  q.header.stamp = {1700000001, 999999999};
  q.header.frame_id = "head_rgbd_sensor";
  q.query_id = "q-7";
  q.image.header = q.header;
  q.image.height = 2;
  q.image.width = 3;
  q.image.encoding = "rgb8";
  q.image.step = 10;  // padded rows
  for (int i = 0; i < 20; ++i) q.image.data.push_back(static_cast<std::uint8_t>(i * 13));
  q.target = {1, 0, 1, 2, false};
  q.source = {0, 0, 2, 3, true};
  return q;
}

TEST(RosConvert, FetchQueryRoundTrip) {
  const auto q = make_ros_query();
  const auto back = from_msg(*to_msg(q));
  EXPECT_EQ(back.header.stamp.sec, q.header.stamp.sec);
  EXPECT_EQ(back.header.stamp.nanosec, q.header.stamp.nanosec);
  EXPECT_EQ(back.header.frame_id, q.header.frame_id);
  EXPECT_EQ(back.query_id, q.query_id);
  EXPECT_EQ(back.image.encoding, "rgb8");
  EXPECT_EQ(back.image.step, 10u);
  EXPECT_EQ(back.image.data, q.image.data);
  EXPECT_EQ(back.target.x_offset, 1u);
  EXPECT_EQ(back.target.height, 1u);
  EXPECT_EQ(back.target.width, 2u);
  EXPECT_TRUE(back.source.do_rectify);
}

TEST(RosConvert, FetchInstructionAndDiagnosticsRoundTrip) {
  const auto i = make_ros_instruction();
  const auto bi = from_msg(*to_msg(i));
  EXPECT_EQ(bi.header.frame_id, "cam");
  EXPECT_EQ(bi.instruction, i.instruction);
  EXPECT_EQ(bi.log_probability, -3.25f);
  EXPECT_EQ(bi.model_id, i.model_id);

  msg::ros::DiagnosticArray a;
  a.header.stamp = msg::ros::time_from_ns(1'700'000'000'123'456'789);
  a.status.push_back(
      {msg::ros::DiagnosticLevel::kWarn, "aben/gateway#1", "serving", "host", {{"served", "3"}}});
  a.status.push_back({msg::ros::DiagnosticLevel::kStale, "aben/encoder#1", "no heartbeat", "host", {}});
  const auto ba = from_msg(*to_msg(a));
  EXPECT_EQ(ba.header.stamp.sec, 1'700'000'000);
  EXPECT_EQ(ba.header.stamp.nanosec, 123'456'789u);
  ASSERT_EQ(ba.status.size(), 2u);
  EXPECT_EQ(ba.status[0].level, msg::ros::DiagnosticLevel::kWarn);
  EXPECT_EQ(ba.status[0].values.at(0).value, "3");
  EXPECT_EQ(ba.status[1].level, msg::ros::DiagnosticLevel::kStale);
}

TEST(RosConvert, WhatAPeerSendsIsBounded) {
  auto q = make_ros_query();
  q.query_id.assign(msg::bounds::kId + 1, 'x');
  try {
    (void)from_msg(*to_msg(q));
    FAIL() << "a 257-byte query_id was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("FetchQuery.query_id: longer than 256 bytes", 0), 0u) << e.what();
  }
  auto raw = to_msg(make_ros_query());
  std::uint8_t* const buffer = raw->image.data._buffer;
  raw->image.data._length = 30;  // a length without its bytes: caught before any copy
  raw->image.data._buffer = nullptr;
  EXPECT_THROW((void)from_msg(*raw), std::invalid_argument);
  raw->image.data._buffer = buffer;  // what the sample's destructor releases
  raw->image.data._length = 20;

  msg::ros::DiagnosticArray a;
  a.status.push_back({});
  auto bad = to_msg(a);
  bad->status._buffer[0].level = 9;
  try {
    (void)from_msg(*bad);
    FAIL() << "level 9 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("DiagnosticArray.status[0].level"), std::string::npos) << e.what();
  }
}

// What a writer of the ROS face puts on the wire: encapsulation CDR_LE (0x0001), i.e. XCDR1,
// not XCDR2's D_CDR2_LE (0x0009) of aben's appendable native types.
std::array<unsigned char, 4> encapsulation_of_first_sample(Participant& p, dds_entity_t reader) {
  std::array<unsigned char, 4> header{};
  for (int i = 0; i < 200; ++i) {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader, &sd, 1, &info, DDS_ANY_STATE) == 1) {
      ddsi_serdata_to_ser(sd, 0, header.size(), header.data());
      ddsi_serdata_unref(sd);
      return header;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (void)p;
  ADD_FAILURE() << "no sample";
  return header;
}

TEST(RosConvert, RosFaceSamplesGoOutAsPlainCdr) {
  Participant p;
  Topic<msg::ros::FetchInstruction> ros_topic(p);
  Writer<msg::ros::FetchInstruction> w(p, ros_topic, writer_qos(topics::kRosFetchInstruction));
  Reader<msg::ros::FetchInstruction> r(p, ros_topic, reader_qos(topics::kRosFetchInstruction));
  w.write(make_ros_instruction());
  const auto ros_header = encapsulation_of_first_sample(p, r.handle());
  EXPECT_EQ(ros_header[0], 0x00);
  EXPECT_EQ(ros_header[1], 0x01);  // CDR_LE

  Topic<msg::RunControl> native_topic(p);
  Writer<msg::RunControl> nw(p, native_topic, writer_qos(topics::kRunControl));
  Reader<msg::RunControl> nr(p, native_topic, reader_qos(topics::kRunControl));
  msg::RunControl rc;
  rc.run_id = "r";
  nw.write(rc);
  const auto native_header = encapsulation_of_first_sample(p, nr.handle());
  EXPECT_EQ(native_header[1], 0x09);  // D_CDR2_LE: the contrast that makes the check mean something
}

}  // namespace
}  // namespace aben::dds
