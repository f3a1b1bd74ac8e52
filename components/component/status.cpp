#include "component/status.hpp"

#include <chrono>
#include <cmath>

namespace aben::component {

StatusTracker::StatusTracker(msg::ComponentKind kind, std::string instance_id, std::string host,
                             std::int32_t pid)
    : kind_(kind), instance_id_(std::move(instance_id)), host_(std::move(host)), pid_(pid) {}

void StatusTracker::processed(double latency_ms) {
  const std::lock_guard lock(mutex_);
  ++processed_;
  if (std::isfinite(latency_ms) && latency_ms > 0) latency_sum_ms_ += latency_ms;
}

void StatusTracker::rejected(const std::string& reason) {
  const std::lock_guard lock(mutex_);
  ++rejected_;
  last_error_ = reason.size() > 512 ? reason.substr(0, 509) + "..." : reason;
}

void StatusTracker::set_queue_length(std::uint32_t n) {
  const std::lock_guard lock(mutex_);
  queue_length_ = n;
}
void StatusTracker::set_state(msg::ComponentState s) {
  const std::lock_guard lock(mutex_);
  state_ = s;
}
std::uint64_t StatusTracker::processed_count() const {
  const std::lock_guard lock(mutex_);
  return processed_;
}
std::uint64_t StatusTracker::rejected_count() const {
  const std::lock_guard lock(mutex_);
  return rejected_;
}
double StatusTracker::mean_latency_ms() const {
  const std::lock_guard lock(mutex_);
  return mean_latency_locked();
}
double StatusTracker::mean_latency_locked() const {
  return processed_ ? latency_sum_ms_ / static_cast<double>(processed_) : 0.0;
}
msg::ComponentState StatusTracker::state() const {
  const std::lock_guard lock(mutex_);
  return state_;
}

msg::ComponentStatus StatusTracker::snapshot(std::int64_t time_ns) const {
  const std::lock_guard lock(mutex_);
  msg::ComponentStatus s;
  s.kind = kind_;
  s.instance_id = instance_id_;
  s.host = host_;
  s.pid = pid_;
  s.state = state_;
  s.processed_count = processed_;
  s.rejected_count = rejected_;
  s.queue_length = queue_length_;
  s.mean_latency_ms = mean_latency_locked();
  s.last_error = last_error_;
  s.status_time_ns = time_ns;
  return s;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace aben::component
