#pragma once
// Waiting without polling: WaitSet, GuardCondition, and ShutdownSignal, which triggers a
// guard condition on SIGINT / SIGTERM so a waitset loop can end cleanly.
#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "aben/dds/entity.hpp"
#include "aben/dds/participant.hpp"

namespace aben::dds {

class GuardCondition {
 public:
  explicit GuardCondition(const Participant& participant);
  void set(bool triggered);
  bool triggered() const;
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

class WaitSet {
 public:
  explicit WaitSet(const Participant& participant);
  // A waitset of the whole library, which may hold the conditions of several participants (the
  // gateway's ROS face and native side, on two domains).
  WaitSet();
  // Attaches a reader's data_condition(), a guard condition, an endpoint...; `token` is
  // what wait() reports when it triggers.
  void attach(dds_entity_t entity, dds_attach_t token);
  void detach(dds_entity_t entity);
  // Blocks until an attached entity is triggered or `timeout` passes; returns the tokens of
  // the triggered entities (empty on timeout).
  std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout);
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
  std::vector<dds_entity_t> attached_;
};

// Installs handlers for SIGINT and SIGTERM (restored by the destructor). A signal sets
// requested() and triggers condition(): attach it to your WaitSet. The handler only
// writes to a pipe; a helper thread triggers the guard condition (the Cyclone call is
// not async-signal-safe). At most one ShutdownSignal may exist at a time.
class ShutdownSignal {
 public:
  explicit ShutdownSignal(const Participant& participant);
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  bool requested() const { return requested_.load(); }
  // The signal number that asked for shutdown, 0 when none or when request() was used.
  int signal_number() const { return signal_.load(); }
  // Asks for shutdown from code (tests, end of input).
  void request();
  dds_entity_t condition() const { return guard_.handle(); }

 private:
  void watch();

  GuardCondition guard_;
  int pipe_[2] = {-1, -1};
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::thread watcher_;
};

}  // namespace aben::dds
