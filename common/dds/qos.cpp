#include "aben/dds/qos.hpp"

#include <stdexcept>
#include <utility>

namespace aben::dds {

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::~Qos() {
  if (qos_) dds_delete_qos(qos_);
}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_, other.qos_); }
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) dds_copy_qos(qos_, other.qos_);
  return *this;
}
// A moved-from Qos holds a fresh empty QoS, so it stays usable.
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, dds_create_qos())) {}
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}

Qos& Qos::reliable(std::chrono::nanoseconds max_blocking_time) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking_time.count());
  return *this;
}
Qos& Qos::best_effort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::keep_all() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::keep_last(std::int32_t depth) {
  if (depth < 1)
    throw std::invalid_argument("Qos::keep_last: depth must be >= 1, got " + std::to_string(depth));
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::volatile_durability() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::transient_local() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::durability_service_keep_all() {
  dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::resource_limits(const ResourceLimits& l) {
  dds_qset_resource_limits(qos_, l.max_samples, l.max_instances, l.max_samples_per_instance);
  return *this;
}
Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ptrs;
  ptrs.reserve(names.size());
  for (const auto& n : names) ptrs.push_back(n.c_str());
  dds_qset_partition(qos_, static_cast<std::uint32_t>(ptrs.size()), ptrs.empty() ? nullptr : ptrs.data());
  return *this;
}
Qos& Qos::autodispose(bool on) {
  dds_qset_writer_data_lifecycle(qos_, on);
  return *this;
}

bool Qos::is_reliable() const {
  dds_reliability_kind_t kind;
  dds_duration_t blocking;
  return dds_qget_reliability(qos_, &kind, &blocking) && kind == DDS_RELIABILITY_RELIABLE;
}
std::chrono::nanoseconds Qos::max_blocking_time() const {
  dds_reliability_kind_t kind;
  dds_duration_t blocking = 0;
  if (!dds_qget_reliability(qos_, &kind, &blocking)) return std::chrono::nanoseconds{0};
  return std::chrono::nanoseconds{blocking};
}
bool Qos::is_keep_all() const {
  dds_history_kind_t kind;
  std::int32_t depth;
  return dds_qget_history(qos_, &kind, &depth) && kind == DDS_HISTORY_KEEP_ALL;
}
std::int32_t Qos::history_depth() const {
  dds_history_kind_t kind;
  std::int32_t depth = 1;
  if (!dds_qget_history(qos_, &kind, &depth)) return 1;
  return kind == DDS_HISTORY_KEEP_ALL ? DDS_LENGTH_UNLIMITED : depth;
}
bool Qos::is_transient_local() const {
  dds_durability_kind_t kind;
  return dds_qget_durability(qos_, &kind) && kind == DDS_DURABILITY_TRANSIENT_LOCAL;
}
ResourceLimits Qos::resource_limits() const {
  ResourceLimits l;
  dds_qget_resource_limits(qos_, &l.max_samples, &l.max_instances, &l.max_samples_per_instance);
  return l;
}
std::vector<std::string> Qos::partitions() const {
  std::uint32_t n = 0;
  char** ps = nullptr;
  std::vector<std::string> out;
  if (!dds_qget_partition(qos_, &n, &ps)) return out;
  for (std::uint32_t i = 0; i < n; ++i) {
    out.emplace_back(ps[i]);
    dds_free(ps[i]);
  }
  dds_free(ps);
  return out;
}

Qos qos_reliable_keep_all(std::chrono::nanoseconds max_blocking_time, std::int32_t max_samples) {
  Qos q;
  q.reliable(max_blocking_time).keep_all().volatile_durability();
  if (max_samples != DDS_LENGTH_UNLIMITED)
    q.resource_limits({max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED});
  return q;
}

Qos qos_reliable_keep_all_transient_local() {
  Qos q = qos_reliable_keep_all();
  q.transient_local().durability_service_keep_all();
  return q;
}

Qos qos_reliable_keep_last(std::int32_t depth) {
  Qos q;
  q.reliable(std::chrono::milliseconds(100)).keep_last(depth).volatile_durability();
  return q;
}

Qos qos_transient_local(std::int32_t depth) {
  Qos q;
  q.reliable(std::chrono::milliseconds(100)).keep_last(depth).transient_local();
  return q;
}

Qos qos_best_effort_sensor(std::int32_t depth) {
  Qos q;
  q.best_effort().keep_last(depth).volatile_durability();
  return q;
}

}  // namespace aben::dds
