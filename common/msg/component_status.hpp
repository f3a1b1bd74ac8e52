#pragma once
// The heartbeat every component publishes (about once a second and on state changes).
#include <cstdint>
#include <string>
#include <string_view>

namespace aben::msg {

enum class ComponentKind { kOther, kCapture, kEncoder, kDecoder, kMetrics, kInspect, kDemo, kGateway };
enum class ComponentState { kStarting, kRunning, kIdle, kDraining, kStopped, kFailed };
std::string_view to_string(ComponentKind k);   // "capture", "encoder", ...
std::string_view to_string(ComponentState s);  // "starting", "running", ...

struct ComponentStatus {
  ComponentKind kind = ComponentKind::kOther;  // key, with instance_id
  std::string instance_id;                     // e.g. "encoder#1"
  std::string host;
  std::int32_t pid = 0;
  ComponentState state = ComponentState::kStarting;
  std::uint64_t processed_count = 0;
  std::uint64_t rejected_count = 0;
  std::uint32_t queue_length = 0;
  double mean_latency_ms = 0;
  std::string last_error;
  std::int64_t status_time_ns = 0;
};

// Throws std::invalid_argument naming the field: empty instance id, non-finite or
// negative latency.
void validate(const ComponentStatus& s);

}  // namespace aben::msg
