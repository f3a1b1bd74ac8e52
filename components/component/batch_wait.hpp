#pragma once
// The bounded wait of dynamic batching (aben-decoder --batch N --batch-wait MS): queries that
// arrive together are decoded in one model call, and no query waits longer than the bound.
//
// Policy: decode now when `batch` inputs are queued, when the wait is off, or when the oldest
// queued input has waited `bound` (measured from when it was queued); otherwise wait for more
// inputs, at most until that deadline. A pure function of the queue and the clock, so the unit
// tests drive it with made-up time points.
#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "component/work_share.hpp"

namespace aben::component {

// How long the worker may still wait for more inputs before it must process what is queued:
// zero means "process now". `oldest` is when the oldest queued input was queued; `queued` 0
// returns zero (nothing to wait for: the caller waits for inputs instead).
template <typename TimePoint>
typename TimePoint::duration batch_wait_left(std::size_t queued, std::size_t batch, TimePoint oldest,
                                             TimePoint now, std::chrono::milliseconds bound) {
  using Duration = typename TimePoint::duration;
  if (queued == 0 || queued >= batch || bound <= std::chrono::milliseconds::zero()) return Duration::zero();
  const TimePoint deadline = oldest + std::chrono::duration_cast<Duration>(bound);
  return now >= deadline ? Duration::zero() : deadline - now;
}

// Throws std::invalid_argument unless 0 <= bound and, when the work share passes stalled peers
// over (stall_after > 0), 2 * bound <= stall_after: a worker gathering a batch still shows its
// outputs well within the time its peers allow, so the wait never makes them claim its work.
inline void check_batch_wait(std::chrono::milliseconds bound, const WorkShareOptions& share) {
  if (bound < std::chrono::milliseconds::zero())
    throw std::invalid_argument("--batch-wait: " + std::to_string(bound.count()) + " ms is negative");
  if (share.stall_after > std::chrono::milliseconds::zero() && 2 * bound > share.stall_after)
    throw std::invalid_argument("--batch-wait: " + std::to_string(bound.count()) +
                                " ms must be at most half of --stall-after (" +
                                std::to_string(share.stall_after.count()) + " ms)");
}

}  // namespace aben::component
