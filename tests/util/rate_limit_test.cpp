#include "aben/util/rate_limit.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace aben::util {
namespace {

using namespace std::chrono_literals;
using Clock = RateLimiter::Clock;

TEST(RateLimiter, OneLinePerClassPerPeriodWithTheCountOfTheRest) {
  RateLimiter limiter(1s);
  const auto t0 = Clock::now();
  const auto first = limiter.admit("unannounced", t0);
  EXPECT_TRUE(first.emit);
  EXPECT_EQ(first.suppressed, 0u);
  for (int k = 0; k < 1000; ++k) EXPECT_FALSE(limiter.admit("unannounced", t0 + 1ms * k).emit);
  // Another class has its own budget.
  EXPECT_TRUE(limiter.admit("scene-graph", t0 + 10ms).emit);
  const auto next = limiter.admit("unannounced", t0 + 1s);
  EXPECT_TRUE(next.emit);
  EXPECT_EQ(next.suppressed, 1000u);
  EXPECT_EQ(limiter.total_suppressed(), 1000u);
  EXPECT_EQ(RateLimiter::more_like_it(next.suppressed), " (... and 1000 more like it)");
  EXPECT_EQ(RateLimiter::more_like_it(0), "");
}

TEST(RateLimiter, DrainReportsHeldBackLinesOnceThePeriodIsOver) {
  RateLimiter limiter(1s);
  const auto t0 = Clock::now();
  limiter.admit("a", t0);
  limiter.admit("a", t0 + 1ms);
  limiter.admit("a", t0 + 2ms);
  EXPECT_TRUE(limiter.drain(t0 + 500ms).empty());  // still within the period
  const auto drained = limiter.drain(t0 + 1s);
  ASSERT_EQ(drained.size(), 1u);
  EXPECT_EQ(drained[0].first, "a");
  EXPECT_EQ(drained[0].second, 2u);
  EXPECT_TRUE(limiter.drain(t0 + 5s).empty());  // reported once
  // After a drain the next line goes out at once, with nothing more to report.
  const auto d = limiter.admit("a", t0 + 1s + 1ms);
  EXPECT_TRUE(d.emit);
  EXPECT_EQ(d.suppressed, 0u);
}

TEST(RateLimiter, TheClassTableIsBounded) {
  RateLimiter limiter(1s, 2);
  const auto t0 = Clock::now();
  EXPECT_TRUE(limiter.admit("a", t0).emit);
  EXPECT_TRUE(limiter.admit("b", t0).emit);
  EXPECT_TRUE(limiter.admit("c", t0).emit);   // the first of "other"
  EXPECT_FALSE(limiter.admit("d", t0).emit);  // shares "other"
  const auto drained = limiter.drain(t0 + 1s);
  ASSERT_EQ(drained.size(), 1u);
  EXPECT_EQ(drained[0].first, "other");
}

TEST(RateLimiter, IsSafeFromSeveralThreads) {
  RateLimiter limiter(1h);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int k = 0; k < 10000; ++k) limiter.admit("x");
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(limiter.total_suppressed(), 4u * 10000u - 1u);
}

}  // namespace
}  // namespace aben::util
