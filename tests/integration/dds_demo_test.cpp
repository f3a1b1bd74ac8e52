// The demo publisher and subscriber as separate processes over the loopback config:
// 1,000 reliable keep-all 640x480 images, partition and domain isolation, malformed
// samples, and clean shutdown on SIGTERM.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>

#include "support/child_process.hpp"

namespace aben::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kBin = ABEN_BIN_DIR;

std::string partition(const std::string& tag) { return "itest-" + tag + "-" + std::to_string(::getpid()); }
std::string log_prefix(const std::string& tag) {
  return std::string(ABEN_BINARY_DIR) + "/tests/dds_demo_test-" + tag + "-" + std::to_string(::getpid());
}

std::vector<std::string> sub_args(const std::string& part, std::vector<std::string> extra) {
  std::vector<std::string> a{kBin + "/aben-demo-sub", "--partition", part, "--log-level", "info"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> pub_args(const std::string& part, std::vector<std::string> extra) {
  std::vector<std::string> a{kBin + "/aben-demo-pub", "--partition", part,
                             "--no-progress",         "--log-level", "info"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Sends SIGTERM to `child` (the demo's `role`) and expects a clean exit within a second; `seconds`
// receives how long it took. Fatal when the child does not exit at all.
void stop_with_sigterm(Child& child, const std::string& role, double& seconds) {
  const auto t0 = Clock::now();
  child.signal(SIGTERM);
  const auto rc = child.wait_for(5s);
  seconds = seconds_since(t0);
  ASSERT_TRUE(rc.has_value()) << role << " ignored SIGTERM\n" << child.err();
  EXPECT_EQ(*rc, 0) << child.err();
  EXPECT_LT(seconds, 1.0);
}

TEST(DdsDemo, ThousandLargeImagesArriveIntactAndInOrder) {
  const auto part = partition("thousand");
  Child sub(sub_args(part, {"--count", "1000", "--idle-timeout", "30"}), log_prefix("thousand-sub"));
  ASSERT_TRUE(sub.wait_for_log("listening", 10s)) << sub.err();
  const auto t0 = Clock::now();
  Child pub(pub_args(part, {"--count", "1000", "--width", "640", "--height", "480"}),
            log_prefix("thousand-pub"));
  const auto pub_rc = pub.wait_for(120s);
  const auto sub_rc = sub.wait_for(60s);
  const double elapsed = seconds_since(t0);
  ASSERT_TRUE(pub_rc.has_value()) << "publisher did not finish\n" << pub.err();
  ASSERT_TRUE(sub_rc.has_value()) << "subscriber did not finish\n" << sub.err();
  EXPECT_EQ(*pub_rc, 0) << pub.err();
  EXPECT_EQ(*sub_rc, 0) << sub.err();
  auto s = summary_fields(sub.out(), "received");
  auto p = summary_fields(pub.out(), "sent");
  EXPECT_EQ(p["sent"], "1000");
  EXPECT_EQ(p["acked"], "1");
  EXPECT_EQ(s["received"], "1000") << sub.out() << sub.err();
  EXPECT_EQ(s["in_order"], "1000");
  EXPECT_EQ(s["corrupt"], "0");
  EXPECT_EQ(s["rejected"], "0");
  EXPECT_EQ(s["bytes"], std::to_string(1000ull * 640 * 480 * 3));
  EXPECT_EQ(s["ok"], "1");
  std::printf("1000 x 640x480 rgb8 images: %.2f s end to end (publisher %s s, %s MB/s; subscriber %s MB/s)\n",
              elapsed, p["seconds"].c_str(), p["mb_per_s"].c_str(), s["mb_per_s"].c_str());
}

TEST(DdsDemo, OtherPartitionAndOtherDomainReceiveNothing) {
  const auto part = partition("isolation");
  Child same(sub_args(part, {"--count", "50", "--idle-timeout", "30"}), log_prefix("iso-same"));
  Child other_part(sub_args(part + "-other", {}), log_prefix("iso-part"));
  Child other_domain(sub_args(part, {"--domain", "7"}), log_prefix("iso-domain"));
  for (Child* p : {&same, &other_part, &other_domain})
    ASSERT_TRUE(p->wait_for_log("listening", 10s)) << p->err();
  Child pub(pub_args(part, {"--count", "50", "--wait-readers", "1"}), log_prefix("iso-pub"));
  ASSERT_TRUE(pub.wait_for(60s).has_value()) << pub.err();
  ASSERT_TRUE(same.wait_for(30s).has_value()) << same.err();
  auto p = summary_fields(pub.out(), "sent");
  EXPECT_EQ(p["readers"], "1") << "only the reader on the same partition and domain may match";
  EXPECT_EQ(summary_fields(same.out(), "received")["received"], "50");
  std::this_thread::sleep_for(300ms);  // anything misrouted would be in flight by now
  for (Child* other : {&other_part, &other_domain}) {
    other->signal(SIGTERM);
    ASSERT_TRUE(other->wait_for(5s).has_value());
    auto s = summary_fields(other->out(), "received");
    EXPECT_EQ(s["received"], "0") << other->out();
    EXPECT_EQ(s["rejected"], "0");
    EXPECT_EQ(s["end_of_run"], "0");
    EXPECT_EQ(s["interrupted"], "1");
  }
}

TEST(DdsDemo, SigtermStopsBothChildesWithinOneSecond) {
  const auto part = partition("sigterm");
  // A count it never reaches, so neither the publisher's RUN_END nor the count ends it.
  Child sub(sub_args(part, {"--count", "1000000"}), log_prefix("term-sub"));
  ASSERT_TRUE(sub.wait_for_log("listening", 10s)) << sub.err();
  // A publisher in the middle of a long paced run.
  Child pub(pub_args(part, {"--count", "100000", "--rate", "100"}), log_prefix("term-pub"));
  ASSERT_TRUE(pub.wait_for_log("waiting for", 10s)) << pub.err();
  std::this_thread::sleep_for(700ms);
  double pub_s = 0, sub_s = 0;
  ASSERT_NO_FATAL_FAILURE(stop_with_sigterm(pub, "publisher", pub_s));
  EXPECT_EQ(summary_fields(pub.out(), "sent")["interrupted"], "1") << pub.out();

  ASSERT_NO_FATAL_FAILURE(stop_with_sigterm(sub, "subscriber", sub_s));
  auto s = summary_fields(sub.out(), "received");
  EXPECT_EQ(s["interrupted"], "1");
  EXPECT_GT(std::stoull(s["received"]), 0u) << "the paced run should have delivered some queries";
  EXPECT_EQ(s["in_order"], s["received"]);
  std::printf("SIGTERM to exit: publisher %.0f ms, subscriber %.0f ms\n", pub_s * 1e3, sub_s * 1e3);
}

TEST(DdsDemo, MalformedSamplesAreRejectedLoggedAndCounted) {
  const auto part = partition("malformed");
  Child sub(sub_args(part, {"--count", "6", "--idle-timeout", "30"}), log_prefix("bad-sub"));
  ASSERT_TRUE(sub.wait_for_log("listening", 10s)) << sub.err();
  Child pub(pub_args(part, {"--count", "6", "--inject-malformed", "length", "box", "nan"}),
            log_prefix("bad-pub"));
  ASSERT_TRUE(pub.wait_for(60s).has_value()) << pub.err();
  const auto rc = sub.wait_for(30s);
  ASSERT_TRUE(rc.has_value()) << sub.err();
  EXPECT_EQ(*rc, 0) << sub.err();
  EXPECT_EQ(summary_fields(pub.out(), "sent")["malformed_sent"], "3");
  auto s = summary_fields(sub.out(), "received");
  EXPECT_EQ(s["rejected"], "3") << sub.err();
  EXPECT_EQ(s["received"], "6");  // the good samples after the bad ones still arrive
  EXPECT_EQ(s["in_order"], "6");
  EXPECT_EQ(s["ok"], "1");
  const std::string err = sub.err();
  EXPECT_NE(err.find("FetchQuery.image.data"), std::string::npos) << err;
  EXPECT_NE(err.find("FetchQuery.target"), std::string::npos) << err;
  EXPECT_NE(err.find("FetchQuery.source"), std::string::npos) << err;
}

}  // namespace
}  // namespace aben::test
