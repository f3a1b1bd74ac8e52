// WaitSet, GuardCondition and ShutdownSignal (real signals, raised in-process).
#include "aben/dds/waitset.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <stdexcept>

namespace aben::dds {
namespace {

using namespace std::chrono_literals;

TEST(WaitSet, TimesOutWithNothingTriggered) {
  Participant p;
  GuardCondition g(p);
  WaitSet ws(p);
  ws.attach(g.handle(), 7);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(ws.wait(50ms).empty());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 40ms);
}

TEST(WaitSet, ReportsTheTokenOfATriggeredGuard) {
  Participant p;
  GuardCondition a(p), b(p);
  WaitSet ws(p);
  ws.attach(a.handle(), 1);
  ws.attach(b.handle(), 2);
  b.set(true);
  EXPECT_TRUE(b.triggered());
  const auto got = ws.wait(1s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], 2);
  ws.detach(b.handle());
  EXPECT_TRUE(ws.wait(10ms).empty());
}

TEST(ShutdownSignal, SigtermWakesTheWaitSet) {
  Participant p;
  ShutdownSignal shutdown(p);
  WaitSet ws(p);
  ws.attach(shutdown.condition(), 99);
  EXPECT_FALSE(shutdown.requested());
  std::raise(SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  const auto got = ws.wait(2s);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], 99);
  EXPECT_TRUE(shutdown.requested());
  EXPECT_EQ(shutdown.signal_number(), SIGTERM);
}

TEST(ShutdownSignal, SigintAndProgrammaticRequest) {
  Participant p;
  {
    ShutdownSignal shutdown(p);
    std::raise(SIGINT);
    WaitSet ws(p);
    ws.attach(shutdown.condition(), 1);
    EXPECT_EQ(ws.wait(2s).size(), 1u);
    EXPECT_EQ(shutdown.signal_number(), SIGINT);
  }
  ShutdownSignal again(p);  // the first one was removed: a new one may be installed
  again.request();
  EXPECT_TRUE(again.requested());
  EXPECT_EQ(again.signal_number(), 0);
}

TEST(ShutdownSignal, OnlyOneAtATime) {
  Participant p;
  ShutdownSignal first(p);
  EXPECT_THROW(ShutdownSignal second(p), std::logic_error);
}

}  // namespace
}  // namespace aben::dds
