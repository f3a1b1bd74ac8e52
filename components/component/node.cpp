#include "component/node.hpp"

#include <unistd.h>

namespace aben::component {

Node::Node(msg::ComponentKind kind, const CommonOptions& options, bool handle_signals)
    : options_(options),
      participant_(options.dds_domain()),
      partitions_(options.partitions()),
      stop_(participant_),
      status_(kind,
              options.instance_id.empty()
                  ? std::string(msg::to_string(kind)) + "#" + std::to_string(::getpid())
                  : options.instance_id,
              host_name(), static_cast<std::int32_t>(::getpid())),
      status_topic_(participant_),
      status_writer_(participant_, status_topic_, dds::writer_qos(dds::topics::kComponentStatus),
                     partitions_) {
  if (handle_signals) shutdown_.emplace(participant_);
  heartbeat_thread_ = std::thread([this] {
    std::unique_lock lock(heartbeat_mutex_);
    while (!heartbeat_wake_.wait_for(lock, heartbeat(), [this] { return closing_; })) {
      try {
        status_writer_.write(status_.snapshot(now_ns()));
      } catch (const std::exception& e) {
        log::warn("heartbeat not published: ", e.what());
      }
    }
  });
}

Node::~Node() {
  {
    const std::lock_guard lock(heartbeat_mutex_);
    closing_ = true;
  }
  heartbeat_wake_.notify_all();
  heartbeat_thread_.join();
  try {
    status_.set_state(status_.state() == msg::ComponentState::kFailed ? msg::ComponentState::kFailed
                                                                      : msg::ComponentState::kStopped);
    status_writer_.write(status_.snapshot(now_ns()));
    (void)status_writer_.wait_for_acks(std::chrono::milliseconds(200));
  } catch (...) {
    // Best effort: the process is going away.
  }
}

void Node::attach_stop(dds::WaitSet& ws, dds_attach_t token) const {
  ws.attach(stop_.handle(), token);
  if (shutdown_) ws.attach(shutdown_->condition(), token);
}

bool Node::stop_requested() const { return (shutdown_ && shutdown_->requested()) || stop_.triggered(); }

void Node::request_stop() { stop_.set(true); }

std::chrono::nanoseconds Node::heartbeat(bool force) {
  if (force) status_writer_.write(status_.snapshot(now_ns()));
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(options_.status_period_s));
}

void Node::set_state(msg::ComponentState s) {
  status_.set_state(s);
  heartbeat(true);
}

}  // namespace aben::component
