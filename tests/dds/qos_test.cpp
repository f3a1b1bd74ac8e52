// QoS profile contents, the Qos wrapper, and Error text.
#include "aben/dds/qos.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "aben/dds/error.hpp"
#include "aben/dds/participant.hpp"

namespace aben::dds {
namespace {

using namespace std::chrono_literals;

TEST(QosProfiles, ReliableKeepAll) {
  const Qos q = qos_reliable_keep_all();
  EXPECT_TRUE(q.is_reliable());
  EXPECT_TRUE(q.is_keep_all());
  EXPECT_EQ(q.history_depth(), DDS_LENGTH_UNLIMITED);
  EXPECT_FALSE(q.is_transient_local());
  EXPECT_EQ(q.max_blocking_time(), kDefaultMaxBlockingTime);
  EXPECT_EQ(q.resource_limits(), ResourceLimits{});
  const Qos bounded = qos_reliable_keep_all(250ms, 16);
  EXPECT_EQ(bounded.max_blocking_time(), 250ms);
  EXPECT_EQ(bounded.resource_limits().max_samples, 16);
  EXPECT_TRUE(bounded.is_keep_all());
}

TEST(QosProfiles, ReliableKeepLast) {
  const Qos q = qos_reliable_keep_last(5);
  EXPECT_TRUE(q.is_reliable());
  EXPECT_FALSE(q.is_keep_all());
  EXPECT_EQ(q.history_depth(), 5);
  EXPECT_FALSE(q.is_transient_local());
}

TEST(QosProfiles, TransientLocal) {
  const Qos q = qos_transient_local(3);
  EXPECT_TRUE(q.is_reliable());
  EXPECT_TRUE(q.is_transient_local());
  EXPECT_EQ(q.history_depth(), 3);
}

TEST(QosProfiles, ReliableKeepAllTransientLocal) {
  const Qos q = qos_reliable_keep_all_transient_local();
  EXPECT_TRUE(q.is_reliable());
  EXPECT_TRUE(q.is_keep_all());
  EXPECT_TRUE(q.is_transient_local());
  dds_history_kind_t kind = DDS_HISTORY_KEEP_LAST;
  int32_t depth = 0, max_samples = 0, max_instances = 0, max_per_instance = 0;
  dds_duration_t cleanup = -1;
  ASSERT_TRUE(dds_qget_durability_service(q.get(), &cleanup, &kind, &depth, &max_samples, &max_instances,
                                          &max_per_instance));
  EXPECT_EQ(kind, DDS_HISTORY_KEEP_ALL);  // late joiners get every sample, not the last per instance
}

TEST(QosProfiles, BestEffortSensor) {
  const Qos q = qos_best_effort_sensor();
  EXPECT_FALSE(q.is_reliable());
  EXPECT_FALSE(q.is_keep_all());
  EXPECT_EQ(q.history_depth(), 1);
}

TEST(Qos, RejectsZeroDepth) { EXPECT_THROW(qos_reliable_keep_last(0), std::invalid_argument); }

TEST(Qos, PartitionsAndResourceLimits) {
  Qos q;
  EXPECT_TRUE(q.partitions().empty());
  q.partitions({"lab", "eval-*"}).resource_limits({8, 4, 2});
  EXPECT_EQ(q.partitions(), (std::vector<std::string>{"lab", "eval-*"}));
  EXPECT_EQ(q.resource_limits(), (ResourceLimits{8, 4, 2}));
}

TEST(Qos, CopyIsDeepAndMoveLeavesUsableQos) {
  Qos a = qos_reliable_keep_last(4);
  Qos b = a;
  b.keep_last(9);
  EXPECT_EQ(a.history_depth(), 4);
  EXPECT_EQ(b.history_depth(), 9);
  Qos c = std::move(a);
  EXPECT_EQ(c.history_depth(), 4);
  a.keep_last(2);  // moved-from is still a valid QoS
  EXPECT_EQ(a.history_depth(), 2);
}

TEST(Error, CarriesRetcodeText) {
  try {
    check(DDS_RETCODE_BAD_PARAMETER, "dds_frobnicate 'x'");
    FAIL() << "check did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    const std::string what = e.what();
    EXPECT_EQ(what, std::string("dds_frobnicate 'x': ") + dds_strretcode(DDS_RETCODE_BAD_PARAMETER));
    EXPECT_NE(what.find("Bad Parameter"), std::string::npos) << what;
  }
  EXPECT_EQ(check(7, "ok"), 7);
}

TEST(Error, RealFailureFromCyclone) {
  // An invalid domain id is refused by Cyclone itself.
  try {
    Participant p(static_cast<dds_domainid_t>(0xfffffff0u));
    FAIL() << "participant on an invalid domain was created";
  } catch (const Error& e) {
    EXPECT_LT(e.code(), 0);
    // Without CYCLONEDDS_URI the domain is created first, from the built-in config, and that
    // call is the one refused.
    const std::string what = e.what();
    EXPECT_TRUE(what.find("dds_create_participant") != std::string::npos ||
                what.find("dds_create_domain") != std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace aben::dds
