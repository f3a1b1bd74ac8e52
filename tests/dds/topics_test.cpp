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
  EXPECT_EQ(find_topic("rt/aben/fetch_query"), nullptr);
  EXPECT_EQ(&MessageTraits<msg::FetchQuery>::kTopic, &topics::kFetchQuery);
  EXPECT_EQ(MessageTraits<msg::EncodedFeatures>::kTopicName, "aben/encoded_features");
  EXPECT_EQ(&MessageTraits<msg::RunControl>::kTopic, &topics::kRunControl);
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
