#pragma once
// The capture's flow control: at most `window` queries published and not yet answered by an
// Instruction. Every query the pipeline holds (in the readers of encoders, decoders and
// metrics, in the workers' queues and parked inputs) is one of these, so the window bounds the
// pipeline's memory without reader resource limits, which stall reliable writers in Cyclone
// 0.10 (docs/reliability.md, "Flow control"). It cannot deadlock: no reader limits anything, so
// every write completes, and each slot is freed by its answer or, for a query nobody answers
// (rejected by a worker, lost with every worker of a kind), after `answer_timeout`.
// Pure logic, no DDS.
#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace aben::component {

class InFlightWindow {
 public:
  using Clock = std::chrono::steady_clock;

  // window 0: unlimited (no flow control).
  InFlightWindow(std::size_t window, std::chrono::milliseconds answer_timeout)
      : window_(window), answer_timeout_(answer_timeout) {}

  bool full() const { return window_ > 0 && pending_.size() >= window_; }
  std::size_t size() const { return pending_.size(); }
  std::size_t window() const { return window_; }

  void sent(const std::string& request_id, Clock::time_point now) {
    pending_.insert_or_assign(request_id, now);
  }
  // An answer came; false when the id was not pending (another run's, or answered before).
  bool answered(const std::string& request_id) { return pending_.erase(request_id) > 0; }
  // Frees the slots of queries unanswered for answer_timeout, oldest first; returns their ids.
  std::vector<std::string> expire(Clock::time_point now) {
    std::vector<std::string> expired;
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (now - it->second >= answer_timeout_) {
        expired.push_back(it->first);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
    return expired;
  }
  // The time until the oldest pending query expires (answer_timeout when none is pending).
  Clock::duration until_next_expiry(Clock::time_point now) const {
    Clock::duration next = answer_timeout_;
    for (const auto& [id, since] : pending_) next = std::min(next, since + answer_timeout_ - now);
    return std::max(next, Clock::duration::zero());
  }

 private:
  std::size_t window_;
  Clock::duration answer_timeout_;
  std::map<std::string, Clock::time_point> pending_;
};

}  // namespace aben::component
