#pragma once
// The DDS side every component shares: one participant, the stop conditions (SIGINT/SIGTERM
// through dds::ShutdownSignal, and a guard condition for request_stop()), the heartbeat
// writer, and a helper that writes under flow control without giving up on a slow reader.
// Heartbeats go out from a thread of their own, every status period, so a worker busy with a
// long batch is never taken for dead by its peers.
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "aben/dds/dds.hpp"
#include "aben/util/log.hpp"
#include "component/options.hpp"
#include "component/status.hpp"

namespace aben::component {

class Node {
 public:
  using Clock = std::chrono::steady_clock;

  // handle_signals: install the SIGINT/SIGTERM handler (one per process; off in tests that
  // run several components in one process).
  Node(msg::ComponentKind kind, const CommonOptions& options, bool handle_signals = true);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  dds::Participant& participant() { return participant_; }
  const std::vector<std::string>& partitions() const { return partitions_; }
  const CommonOptions& options() const { return options_; }
  StatusTracker& status() { return status_; }

  // Attach both to the component's waitset: they trigger when a stop is asked for.
  void attach_stop(dds::WaitSet& ws, dds_attach_t token) const;
  bool stop_requested() const;
  void request_stop();
  int stop_signal() const { return shutdown_ ? shutdown_->signal_number() : 0; }

  // Publishes the heartbeat now when `force` (the thread publishes it every period); returns
  // the status period, a bound for the component's waits.
  std::chrono::nanoseconds heartbeat(bool force = false);
  void set_state(msg::ComponentState s);  // and publishes at once

  // Writes with reliable keep-all flow control: a write that times out because a reader is
  // behind (or dead and not yet expired) is retried until it succeeds or a stop is asked for.
  // Returns false when stopped before the sample went out.
  template <typename T>
  bool write_blocking(dds::Writer<T>& writer, const T& value, bool unregister = true) {
    for (;;) {
      try {
        if (unregister)
          writer.write_and_unregister(value);
        else
          writer.write(value);
        return true;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT) throw;
        log::warn("write on '", writer.topic_name(), "' blocked by a slow or lost reader: retrying");
        heartbeat();
        if (stop_requested()) return false;
      }
    }
  }

 private:
  CommonOptions options_;
  dds::Participant participant_;
  std::vector<std::string> partitions_;
  std::optional<dds::ShutdownSignal> shutdown_;
  dds::GuardCondition stop_;
  StatusTracker status_;
  dds::Topic<msg::ComponentStatus> status_topic_;
  dds::Writer<msg::ComponentStatus> status_writer_;
  std::mutex heartbeat_mutex_;
  std::condition_variable heartbeat_wake_;
  bool closing_ = false;
  std::thread heartbeat_thread_;  // last member: it starts once everything it uses exists
};

}  // namespace aben::component
