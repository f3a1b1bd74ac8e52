#pragma once
// What a component reports in its heartbeat (aben/component_status): counts, queue length,
// mean latency, state, the last error. Pure bookkeeping, no DDS. Thread-safe: the heartbeat
// thread takes snapshots while the component's loop counts.
#include <cstdint>
#include <mutex>
#include <string>

#include "aben/msg/component_status.hpp"

namespace aben::component {

class StatusTracker {
 public:
  StatusTracker(msg::ComponentKind kind, std::string instance_id, std::string host, std::int32_t pid);

  void processed(double latency_ms);         // one sample handled successfully
  void rejected(const std::string& reason);  // one sample dropped (reason becomes last_error)
  void set_queue_length(std::uint32_t n);
  void set_state(msg::ComponentState s);

  std::uint64_t processed_count() const;
  std::uint64_t rejected_count() const;
  double mean_latency_ms() const;
  msg::ComponentState state() const;
  const std::string& instance_id() const { return instance_id_; }
  msg::ComponentKind kind() const { return kind_; }

  // The heartbeat sample, stamped with `time_ns` (CLOCK_REALTIME).
  msg::ComponentStatus snapshot(std::int64_t time_ns) const;

 private:
  double mean_latency_locked() const;

  mutable std::mutex mutex_;  // guards everything below but the constant identity
  msg::ComponentKind kind_;
  std::string instance_id_, host_;
  std::int32_t pid_;
  msg::ComponentState state_ = msg::ComponentState::kStarting;
  std::uint64_t processed_ = 0, rejected_ = 0;
  std::uint32_t queue_length_ = 0;
  double latency_sum_ms_ = 0;
  std::string last_error_;
};

// What a peer's heartbeat state means to others. A worker that is starting already takes its
// share of the requests (it will serve them once its model is loaded), but the capture's
// --wait-for waits until it serves.
inline bool takes_work(msg::ComponentState s) {
  return s == msg::ComponentState::kStarting || s == msg::ComponentState::kRunning ||
         s == msg::ComponentState::kIdle;
}
inline bool is_serving(msg::ComponentState s) {
  return s == msg::ComponentState::kRunning || s == msg::ComponentState::kIdle;
}

// CLOCK_REALTIME nanoseconds (the wire's timestamps).
std::int64_t now_ns();

}  // namespace aben::component
