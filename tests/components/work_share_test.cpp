#include "component/work_share.hpp"

#include <gtest/gtest.h>

#include <set>

namespace aben::component {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::string rid(int i) { return "run/" + std::to_string(i); }

// The requests rid(0) .. rid(n - 1) that `share` leaves to its peers.
std::vector<int> requests_of_others(const WorkShare<int>& share, int n) {
  std::vector<int> out;
  for (int i = 0; i < n; ++i)
    if (!share.owns(rid(i))) out.push_back(i);
  return out;
}

TEST(WorkShare, AloneItOwnsEverything) {
  WorkShare<int> w("decoder#1");
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(w.owns(rid(i)));
  EXPECT_EQ(w.live(), std::vector<std::string>{"decoder#1"});
}

TEST(WorkShare, TwoWorkersSplitTheRequestsDisjointlyAndCompletely) {
  const auto now = Clock::now();
  WorkShare<int> a("decoder#a"), b("decoder#b");
  a.observe("decoder#b", true, now);
  b.observe("decoder#a", true, now);
  int owned_a = 0, owned_b = 0;
  for (int i = 0; i < 1000; ++i) {
    const bool oa = a.owns(rid(i)), ob = b.owns(rid(i));
    EXPECT_NE(oa, ob) << rid(i);  // exactly one owner
    owned_a += oa;
    owned_b += ob;
  }
  EXPECT_GT(owned_a, 400);  // a fair split
  EXPECT_GT(owned_b, 400);
}

TEST(WorkShare, ADeadPeersParkedRequestsAreClaimedOnce) {
  auto now = Clock::now();
  WorkShare<int> a("a", {.dead_after = 1000ms, .stale_after = 0ms});
  a.observe("b", true, now);
  std::set<int> theirs;
  for (int i : requests_of_others(a, 50)) {
    a.park(rid(i), i, now);
    theirs.insert(i);
  }
  ASSERT_FALSE(theirs.empty());
  // b finishes two of them, then dies.
  const int done1 = *theirs.begin(), done2 = *std::next(theirs.begin());
  a.done(rid(done1));
  a.done(rid(done2));
  EXPECT_TRUE(a.claim(now + 500ms).empty());  // b still alive
  EXPECT_FALSE(a.expire(now + 900ms));
  EXPECT_TRUE(a.expire(now + 1500ms));
  const auto claimed = a.claim(now + 1500ms);
  std::set<int> got(claimed.begin(), claimed.end());
  theirs.erase(done1);
  theirs.erase(done2);
  EXPECT_EQ(got, theirs);
  EXPECT_EQ(a.parked(), 0u);
  EXPECT_TRUE(a.claim(now + 2000ms).empty());
}

TEST(WorkShare, AStoppedPeerLeavesAtOnceAndDoneRequestsAreNotParked) {
  const auto now = Clock::now();
  WorkShare<int> a("a");
  EXPECT_TRUE(a.observe("b", true, now));
  EXPECT_FALSE(a.observe("b", true, now));  // no change
  a.done(rid(7));
  a.park(rid(7), 7, now);  // its output was seen first
  EXPECT_EQ(a.parked(), 0u);
  EXPECT_TRUE(a.observe("b", false, now));  // says stopped
  EXPECT_EQ(a.live().size(), 1u);
}

TEST(WorkShare, StaleParkedRequestsAreClaimedEvenWhenTheOwnerLives) {
  auto now = Clock::now();
  WorkShare<int> a("a", {.dead_after = 100000ms, .stale_after = 2000ms});
  a.observe("b", true, now);
  const std::vector<int> others = requests_of_others(a, 20);
  ASSERT_FALSE(others.empty());
  const int theirs = others.front();
  a.park(rid(theirs), theirs, now);
  EXPECT_TRUE(a.claim(now + 1000ms).empty());
  EXPECT_EQ(a.claim(now + 3000ms), std::vector<int>{theirs});
}

TEST(WorkShare, OnlySelfAndLivePeersAreKnown) {
  const auto now = Clock::now();
  WorkShare<int> a("a", {.dead_after = 1000ms});
  EXPECT_TRUE(a.knows("a"));
  EXPECT_FALSE(a.knows("forger"));  // its outputs must not count as done
  a.observe("b", true, now);
  EXPECT_TRUE(a.knows("b"));
  a.expire(now + 2000ms);
  EXPECT_FALSE(a.knows("b"));
}

TEST(WorkShare, ALivePeerThatShowsNoOutputIsPassedOverAfterStallAfter) {
  const auto t = Clock::now();
  WorkShare<int> a("a", {.dead_after = 100000ms, .stale_after = 0ms, .stall_after = 5000ms});
  a.observe("idle", true, t);  // heartbeats, as a forged one would, but never outputs
  const std::vector<int> others = requests_of_others(a, 20);
  ASSERT_FALSE(others.empty());
  for (int i : others) a.park(rid(i), i, t);
  a.observe("idle", true, t + 4000ms);
  EXPECT_TRUE(a.claim(t + 4000ms).empty());
  a.observe("idle", true, t + 6000ms);  // still heartbeating: alive, yet passed over
  const std::vector<int> claimed = a.claim(t + 6000ms);
  EXPECT_EQ(std::set<int>(claimed.begin(), claimed.end()), std::set<int>(others.begin(), others.end()));
}

TEST(WorkShare, APeerShowingOutputKeepsItsParkedRequests) {
  const auto t = Clock::now();
  WorkShare<int> a("a", {.dead_after = 100000ms, .stale_after = 0ms, .stall_after = 5000ms});
  a.observe("busy", true, t);
  const std::vector<int> others = requests_of_others(a, 20);
  ASSERT_GE(others.size(), 2u);
  for (int i : others) a.park(rid(i), i, t);
  a.done(rid(others[0]), "busy", t + 4000ms);                // its first output
  EXPECT_TRUE(a.claim(t + 8000ms).empty());                  // 4 s since its last output: not stalled
  EXPECT_EQ(a.claim(t + 9500ms).size(), others.size() - 1);  // 5.5 s without output
}

TEST(WorkShare, AFloodOfForgedInstancesKeepsThePeerSetBounded) {
  const auto now = Clock::now();
  WorkShare<int> a("a", {.max_peers = 8});
  for (int i = 0; i < 1000; ++i) a.observe("forged#" + std::to_string(i), true, now);
  EXPECT_EQ(a.live().size(), 9u);  // self and the first 8
  EXPECT_FALSE(a.knows("forged#999"));
}

TEST(WorkShare, OwnerIsStableAcrossViewsOfTheSameSet) {
  const std::vector<std::string> live{"a", "b", "c"};
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(WorkShare<int>::owner_of(rid(i), live), WorkShare<int>::owner_of(rid(i), live));
}

}  // namespace
}  // namespace aben::component
