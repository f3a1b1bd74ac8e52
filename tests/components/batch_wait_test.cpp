// The bounded wait of dynamic batching (component/batch_wait.hpp), on made-up time points.
#include "component/batch_wait.hpp"

#include <gtest/gtest.h>

namespace aben::component {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const Clock::time_point t0{std::chrono::seconds(1000)};

TEST(BatchWait, OffByDefaultProcessesAtOnce) {
  EXPECT_EQ(batch_wait_left(1, 8, t0, t0, 0ms), Clock::duration::zero());
  EXPECT_EQ(batch_wait_left(3, 8, t0, t0 + 1ms, 0ms), Clock::duration::zero());
}

TEST(BatchWait, ALoneInputWaitsForTheBoundFromWhenItWasQueued) {
  EXPECT_EQ(batch_wait_left(1, 8, t0, t0, 20ms), 20ms);
  EXPECT_EQ(batch_wait_left(1, 8, t0, t0 + 5ms, 20ms), 15ms);
  EXPECT_EQ(batch_wait_left(1, 8, t0, t0 + 20ms, 20ms), Clock::duration::zero());
  EXPECT_EQ(batch_wait_left(1, 8, t0, t0 + 1s, 20ms), Clock::duration::zero());  // late wake-up
}

TEST(BatchWait, AFullBatchIsProcessedAtOnce) {
  EXPECT_EQ(batch_wait_left(8, 8, t0, t0, 20ms), Clock::duration::zero());
  EXPECT_EQ(batch_wait_left(9, 8, t0, t0, 20ms), Clock::duration::zero());
  EXPECT_EQ(batch_wait_left(7, 8, t0, t0, 20ms), 20ms);
}

TEST(BatchWait, BatchOneNeverWaits) {
  EXPECT_EQ(batch_wait_left(1, 1, t0, t0, 20ms), Clock::duration::zero());
}

TEST(BatchWait, AnEmptyQueueHasNothingToGather) {
  EXPECT_EQ(batch_wait_left(0, 8, t0, t0, 20ms), Clock::duration::zero());
}

// Inputs that arrive while the worker gathers do not move the deadline: it is the oldest's.
TEST(BatchWait, LaterArrivalsDoNotExtendTheDeadline) {
  const Clock::time_point oldest = t0;
  Clock::duration waited{};
  for (std::size_t queued = 1; queued < 8; ++queued) {
    const auto now = t0 + std::chrono::milliseconds(2 * queued);
    const auto left = batch_wait_left(queued, 8, oldest, now, 20ms);
    EXPECT_EQ((now - t0) + left, 20ms) << queued;
    waited = now - t0;
  }
  EXPECT_LT(waited, 20ms);
}

TEST(BatchWait, TheBoundMustStayWellBelowTheStallTime) {
  WorkShareOptions share;  // stall_after 10 s
  EXPECT_NO_THROW(check_batch_wait(0ms, share));
  EXPECT_NO_THROW(check_batch_wait(5000ms, share));
  EXPECT_THROW(check_batch_wait(5001ms, share), std::invalid_argument);
  EXPECT_THROW(check_batch_wait(-1ms, share), std::invalid_argument);
  share.stall_after = 0ms;  // peers are never passed over for a stall
  EXPECT_NO_THROW(check_batch_wait(8000ms, share));
}

}  // namespace
}  // namespace aben::component
