#include "component/in_flight.hpp"

#include <gtest/gtest.h>

namespace aben::component {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

TEST(InFlightWindow, FillsAtItsSizeAndEachAnswerFreesOneSlot) {
  const auto t = Clock::now();
  InFlightWindow w(3, 10s);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(w.full());
    w.sent("run/" + std::to_string(i), t);
  }
  EXPECT_TRUE(w.full());
  EXPECT_FALSE(w.answered("other-run/0"));  // not ours: frees nothing
  EXPECT_TRUE(w.full());
  EXPECT_TRUE(w.answered("run/1"));
  EXPECT_FALSE(w.full());
  EXPECT_FALSE(w.answered("run/1"));  // a duplicate answer frees nothing more
  EXPECT_EQ(w.size(), 2u);
}

TEST(InFlightWindow, AnUnansweredQueryFreesItsSlotAfterTheTimeout) {
  const auto t = Clock::now();
  InFlightWindow w(2, 5s);
  w.sent("run/0", t);
  w.sent("run/1", t + 2s);
  EXPECT_TRUE(w.expire(t + 4s).empty());
  EXPECT_EQ(w.until_next_expiry(t + 4s), Clock::duration(1s));
  EXPECT_EQ(w.expire(t + 5s), std::vector<std::string>{"run/0"});
  EXPECT_FALSE(w.full());
  EXPECT_EQ(w.expire(t + 8s), std::vector<std::string>{"run/1"});
  EXPECT_EQ(w.until_next_expiry(t + 8s), Clock::duration(5s));  // none pending
}

TEST(InFlightWindow, SizeZeroIsUnlimited) {
  InFlightWindow w(0, 1s);
  for (int i = 0; i < 1000; ++i) w.sent(std::to_string(i), Clock::now());
  EXPECT_FALSE(w.full());
}

}  // namespace
}  // namespace aben::component
