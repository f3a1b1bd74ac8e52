// The topic table: every aben topic has one row, and the QoS a component gets from it is the
// documented profile (docs/architecture.md, "Topics").
#include "aben/dds/topics.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "aben/dds/convert.hpp"

namespace aben::dds {
namespace {

TEST(TopicTable, EveryMessageTypeHasItsRowAndNamesAreUnique) {
  std::set<std::string_view> names;
  for (const auto& row : topics::kAll) {
    EXPECT_TRUE(names.insert(row.name).second) << row.name;
    EXPECT_EQ(row.name.substr(0, 5), "aben/") << row.name;
    EXPECT_EQ(find_topic(row.name), &row);
  }
  EXPECT_EQ(find_topic("aben/no_such_topic"), nullptr);
  EXPECT_EQ(&MessageTraits<msg::FetchQuery>::kTopic, &topics::kFetchQuery);
  EXPECT_EQ(MessageTraits<msg::EncodedFeatures>::kTopicName, "aben/encoded_features");
  EXPECT_EQ(&MessageTraits<msg::RunControl>::kTopic, &topics::kRunControl);
}

// The ROS face as ROS 2 sees it: rt/ names, rosidl type names, ROS 2's default QoS.
TEST(TopicTable, TheRosFaceHasRosNamesTypesAndQos) {
  for (const auto& row : topics::kRosFace) {
    EXPECT_EQ(row.name.substr(0, 3), "rt/") << row.name;
    EXPECT_EQ(find_topic(row.name), &row);
    EXPECT_TRUE(is_ros_face(row));
    EXPECT_EQ("rt" + ros_name(row), row.name);
    for (const Qos& q : {writer_qos(row), reader_qos(row)}) {
      EXPECT_TRUE(q.is_reliable()) << row.name;
      EXPECT_FALSE(q.is_keep_all()) << row.name;
      EXPECT_EQ(q.history_depth(), kRosDefaultDepth) << row.name;
      EXPECT_FALSE(q.is_transient_local()) << row.name;
    }
  }
  EXPECT_EQ(ros_name(topics::kRosFetchQuery), "/aben/fetch_query");
  EXPECT_EQ(ros_name(topics::kFetchQuery), "aben/fetch_query");
  EXPECT_FALSE(is_ros_face(topics::kFetchQuery));
  EXPECT_EQ(MessageTraits<msg::ros::FetchQuery>::kTopicName, "rt/aben/fetch_query");
  EXPECT_STREQ(RawTraits<aben_msgs_msg_dds__FetchQuery_>::descriptor()->m_typename,
               "aben_msgs::msg::dds_::FetchQuery_");
  EXPECT_STREQ(RawTraits<aben_msgs_msg_dds__FetchInstruction_>::descriptor()->m_typename,
               "aben_msgs::msg::dds_::FetchInstruction_");
  EXPECT_STREQ(RawTraits<diagnostic_msgs_msg_dds__DiagnosticArray_>::descriptor()->m_typename,
               "diagnostic_msgs::msg::dds_::DiagnosticArray_");
  // ROS 2 topics are keyless.
  EXPECT_EQ(RawTraits<aben_msgs_msg_dds__FetchQuery_>::descriptor()->m_nkeys, 0u);
  EXPECT_EQ(RawTraits<aben_msgs_msg_dds__FetchInstruction_>::descriptor()->m_nkeys, 0u);
  EXPECT_FALSE(ros_sensor_data_qos().is_reliable());
}

TEST(TopicTable, LosslessTopicsKeepAllAndNoReaderHasResourceLimits) {
  for (const TopicInfo* row : {&topics::kFetchQuery, &topics::kEncodedFeatures, &topics::kInstruction}) {
    const Qos w = writer_qos(*row);
    EXPECT_TRUE(w.is_reliable());
    EXPECT_TRUE(w.is_keep_all());
    EXPECT_EQ(w.max_blocking_time(), kPipelineMaxBlocking);
    EXPECT_FALSE(w.is_transient_local());
    const Qos consumer = reader_qos(*row);
    EXPECT_TRUE(consumer.is_keep_all());
    // A full reader stalls reliable writers in Cyclone 0.10; the capture's window bounds memory.
    EXPECT_EQ(consumer.resource_limits(), ResourceLimits{}) << row->name;
    EXPECT_EQ(reader_qos(*row, ReaderRole::kObserver).resource_limits().max_samples, DDS_LENGTH_UNLIMITED);
    const Qos monitor = reader_qos(*row, ReaderRole::kMonitor);
    EXPECT_FALSE(monitor.is_keep_all());
    EXPECT_EQ(monitor.history_depth(), 64);
  }
}

TEST(TopicTable, StateIsLatchedAndRunMarkersAreKeptForLateReaders) {
  for (const TopicInfo* row : {&topics::kMetricReport, &topics::kComponentStatus}) {
    for (ReaderRole role : {ReaderRole::kConsumer, ReaderRole::kObserver, ReaderRole::kMonitor}) {
      const Qos r = reader_qos(*row, role);
      EXPECT_TRUE(r.is_transient_local()) << row->name;
      EXPECT_EQ(r.history_depth(), 1);
    }
    EXPECT_TRUE(writer_qos(*row).is_transient_local());
  }
  const Qos markers_w = writer_qos(topics::kRunControl), markers_r = reader_qos(topics::kRunControl);
  for (const Qos* q : {&markers_w, &markers_r}) {
    EXPECT_TRUE(q->is_reliable());
    EXPECT_TRUE(q->is_keep_all());
    EXPECT_TRUE(q->is_transient_local());
  }
}

}  // namespace
}  // namespace aben::dds
