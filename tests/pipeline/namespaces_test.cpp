// The pipeline across two network namespaces joined by a veth pair, as on two hosts: capture
// and metrics in one, encoder and decoder in the other, unicast discovery with the config
// made from launch_scripts/cyclonedds-multihost.xml. The 10.x addresses exist only inside
// the namespaces the test makes (and deletes). Skipped without root / CAP_NET_ADMIN.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

struct NetnsPair {
  std::string a, b, addr_a, addr_b;
  bool ok = false;
  std::string why;
  NetnsPair() {
    const int tag = static_cast<int>(::getpid() % 10000);
    a = "abenA" + std::to_string(tag);
    b = "abenB" + std::to_string(tag);
    const int net = 16 + static_cast<int>(::getpid() % 200);
    addr_a = "10.231." + std::to_string(net) + ".1";
    addr_b = "10.231." + std::to_string(net) + ".2";
    if (::geteuid() != 0) {
      why = "not root (needs CAP_NET_ADMIN for ip netns)";
      return;
    }
    if (sh("ip netns add " + a) != 0) {
      why = "`ip netns add` failed (no CAP_NET_ADMIN, or no iproute2)";
      return;
    }
    const std::string va = "abva" + std::to_string(tag), vb = "abvb" + std::to_string(tag);
    const std::vector<std::string> cmds = {"ip netns add " + b,
                                           "ip link add " + va + " type veth peer name " + vb,
                                           "ip link set " + va + " netns " + a,
                                           "ip link set " + vb + " netns " + b,
                                           "ip -n " + a + " addr add " + addr_a + "/24 dev " + va,
                                           "ip -n " + b + " addr add " + addr_b + "/24 dev " + vb,
                                           "ip -n " + a + " link set " + va + " up",
                                           "ip -n " + b + " link set " + vb + " up",
                                           "ip -n " + a + " link set lo up",
                                           "ip -n " + b + " link set lo up"};
    for (const auto& c : cmds)
      if (sh(c) != 0) {
        why = "`" + c + "` failed";
        return;
      }
    ok = true;
  }
  ~NetnsPair() {
    sh("ip netns del " + a);  // deleting a namespace deletes its end of the veth pair, and the pair
    sh("ip netns del " + b);
  }
};

std::string config_for(const std::string& self, const std::string& p1, const std::string& p2) {
  std::string t = read_file(std::string(ABEN_SOURCE_DIR) + "/launch_scripts/cyclonedds-multihost.xml");
  auto replace = [&](const std::string& from, const std::string& to) {
    for (auto pos = t.find(from); pos != std::string::npos; pos = t.find(from, pos + to.size()))
      t.replace(pos, from.size(), to);
  };
  replace("@SELF@", self);
  replace("@PEER1@", p1);
  replace("@PEER2@", p2);
  return t;
}

TEST_F(PipelineTest, TwoNetworkNamespacesRunThePipelineOverUnicast) {
  NetnsPair ns;
  if (!ns.ok) GTEST_SKIP() << "two-namespace test skipped: " << ns.why;
  const auto cfg_a = dir_ / "dds-a.xml", cfg_b = dir_ / "dds-b.xml";
  std::ofstream(cfg_a) << config_for(ns.addr_a, ns.addr_a, ns.addr_b);
  std::ofstream(cfg_b) << config_for(ns.addr_b, ns.addr_a, ns.addr_b);
  const std::map<std::string, std::string> env_a{{"CYCLONEDDS_URI", "file://" + cfg_a.string()}};
  const std::map<std::string, std::string> env_b{{"CYCLONEDDS_URI", "file://" + cfg_b.string()}};
  auto in_ns = [&](const std::string& netns, const std::string& tool, std::vector<std::string> args,
                   const std::string& log, const std::map<std::string, std::string>& env) -> Child& {
    std::vector<std::string> argv{"ip", "netns", "exec", netns, bin(tool), "--partition", partition_};
    argv.insert(argv.end(), args.begin(), args.end());
    children_.push_back(std::make_unique<Child>(argv, (dir_ / log).string(), env));
    return *children_.back();
  };
  Child& metrics =
      in_ns(ns.a, "aben-metrics", {"--out", (dir_ / "metrics").string(), "--runs", "1", "--threads", "1"},
            "metrics", env_a);
  Child& encoder = in_ns(ns.b, "aben-encoder", {"--backbone", backbone_.string()}, "encoder", env_b);
  Child& decoder = in_ns(ns.b, "aben-decoder", {"--model", model_.string()}, "decoder", env_b);
  Child& capture =
      in_ns(ns.a, "aben-capture",
            {"--dataset", data_.string(), "--split", "train", "--limit", "8", "--run-id", "netns",
             "--wait-for", "encoder,decoder,metrics", "--wait-timeout", "60", "--no-progress"},
            "capture", env_a);
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  const auto rows = results("netns");
  EXPECT_EQ(rows.size(), 8u);
  EXPECT_NE(metrics.out().find("(8 of 8 queries"), std::string::npos) << metrics.out();
  EXPECT_EQ(encoder.stop(), 0);
  EXPECT_EQ(decoder.stop(), 0);
  EXPECT_EQ(summary_fields(decoder.err(), "processed").at("processed"), "8");
}

// One private namespace with only lo, multicast enabled on it: there Cyclone's defaults join
// their discovery group, so the test can see whether a configuration uses multicast.
struct LoopbackNetns {
  std::string name = "abenL" + std::to_string(::getpid() % 10000);
  bool ok = false;
  LoopbackNetns() {
    ok = ::geteuid() == 0 && sh("ip netns add " + name) == 0 &&
         sh("ip -n " + name + " link set lo up") == 0 &&
         sh("ip -n " + name + " link set lo multicast on") == 0;
  }
  ~LoopbackNetns() { sh("ip netns del " + name); }
  // Whether a socket in the namespace joined 239.255.0.1 (Cyclone's default discovery group;
  // /proc/net/igmp prints it as 0100FFEF).
  bool joined_default_multicast() const {
    return sh("ip netns exec " + name + " grep -q 0100FFEF /proc/net/igmp") == 0;
  }
};

TEST_F(PipelineTest, WithoutCycloneddsUriComponentsUseTheBuiltInLoopbackConfiguration) {
  LoopbackNetns ns;
  if (!ns.ok) GTEST_SKIP() << "needs root and `ip netns` (CAP_NET_ADMIN)";
  // Runs aben-metrics in the namespace with CYCLONEDDS_URI = uri (empty: unset) and reports
  // whether it joined the multicast group while it ran.
  auto joins_multicast = [&](const std::string& uri, const std::string& log) {
    std::vector<std::string> argv{
        "ip",         "netns", "exec", ns.name, bin("aben-metrics"), "--out", (dir_ / log).string(),
        "--instance", log};
    children_.push_back(std::make_unique<Child>(argv, (dir_ / log).string(),
                                                std::map<std::string, std::string>{{"CYCLONEDDS_URI", uri}}));
    Child& metrics = *children_.back();
    bool joined = false;
    for (int i = 0; i < 30 && !joined; ++i) {
      std::this_thread::sleep_for(100ms);
      joined = ns.joined_default_multicast();
    }
    EXPECT_EQ(metrics.stop(), 0) << metrics.describe();
    return std::make_pair(joined, metrics.err());
  };
  const auto [defaults_joined, defaults_log] = joins_multicast("<CycloneDDS/>", "defaults");
  EXPECT_TRUE(defaults_joined)
      << "Cyclone's defaults should join 239.255.0.1: the check cannot see multicast";
  const auto [builtin_joined, builtin_log] = joins_multicast("", "builtin");
  EXPECT_FALSE(builtin_joined) << "without CYCLONEDDS_URI a component joined the multicast group";
  EXPECT_NE(builtin_log.find("built-in loopback configuration"), std::string::npos) << builtin_log;
}

}  // namespace
}  // namespace aben::pipeline_test
