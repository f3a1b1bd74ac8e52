#pragma once
// An owned dds_qos_t with a fluent setter API, and the named QoS profiles of aben.
//
// Profiles (see docs/architecture.md, "Topics", for which topic uses which):
//   qos_reliable_keep_all()       evaluation traffic: every sample must arrive; a writer
//                                 blocks (up to max_blocking_time) instead of dropping.
//                                 max_samples bounds a reader, but aben's readers leave it
//                                 unlimited: a full reader can stall a reliable writer
//                                 for good in Cyclone 0.10 (see topics.hpp, kLossless).
//   qos_reliable_keep_last(depth) live streams where only the newest samples matter.
//   qos_transient_local(depth)    late joiners get the last `depth` samples per instance
//                                 (model descriptions, component status).
//   qos_reliable_keep_all_transient_local()
//                                 as qos_reliable_keep_all(), and readers matched after a
//                                 write still get every sample the writer has written
//                                 (run markers: few, and none may be lost).
//   qos_best_effort_sensor(depth) raw sensor streams: newest wins, no retransmission.
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace aben::dds {

struct ResourceLimits {
  std::int32_t max_samples = DDS_LENGTH_UNLIMITED;
  std::int32_t max_instances = DDS_LENGTH_UNLIMITED;
  std::int32_t max_samples_per_instance = DDS_LENGTH_UNLIMITED;
  friend bool operator==(const ResourceLimits&, const ResourceLimits&) = default;
};

class Qos {
 public:
  Qos();
  ~Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;

  Qos& reliable(std::chrono::nanoseconds max_blocking_time);
  Qos& best_effort();
  Qos& keep_all();
  Qos& keep_last(std::int32_t depth);
  Qos& volatile_durability();
  Qos& transient_local();
  // What a transient-local writer keeps for late joiners (DDS default: the last sample per
  // instance): every sample, up to the writer's own history.
  Qos& durability_service_keep_all();
  Qos& resource_limits(const ResourceLimits& limits);
  // Publisher / subscriber partitions; an empty list means the default partition "".
  Qos& partitions(const std::vector<std::string>& names);
  // Whether unregistering an instance also disposes it (writers).
  Qos& autodispose(bool on);

  // Queries (for tests and for logging the effective QoS). Unset policies report the
  // DDS defaults: best effort, keep last 1, volatile, unlimited, no partitions.
  bool is_reliable() const;
  std::chrono::nanoseconds max_blocking_time() const;
  bool is_keep_all() const;
  std::int32_t history_depth() const;
  bool is_transient_local() const;
  ResourceLimits resource_limits() const;
  std::vector<std::string> partitions() const;

  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

inline constexpr std::chrono::seconds kDefaultMaxBlockingTime{10};

Qos qos_reliable_keep_all(std::chrono::nanoseconds max_blocking_time = kDefaultMaxBlockingTime,
                          std::int32_t max_samples = DDS_LENGTH_UNLIMITED);
Qos qos_reliable_keep_all_transient_local();
Qos qos_reliable_keep_last(std::int32_t depth);
Qos qos_transient_local(std::int32_t depth = 1);
Qos qos_best_effort_sensor(std::int32_t depth = 1);

}  // namespace aben::dds
