#pragma once
// aben-gateway: the ROS 2 face of a running aben service (docs/ros2.md). It reads
// aben_msgs/FetchQuery on rt/aben/fetch_query (ROS 2's default QoS, and the sensor-data QoS of
// camera drivers), hands each query to the native encoders and decoders as a msg::FetchQuery of
// one never-ending run, and answers with aben_msgs/FetchInstruction on
// rt/aben/fetch_instruction, carrying the query's header unchanged. Health goes out as
// diagnostic_msgs/DiagnosticArray on rt/diagnostics: its own entry and one per native component
// of its partition.
//
//   ROS face (domain --ros-domain, default partition)      native side (--domain, --partition)
//   rt/aben/fetch_query  ------------------------------->  aben/fetch_query
//   rt/aben/fetch_instruction  <-------------------------  aben/instruction
//   rt/diagnostics  <------------------------------------  aben/component_status
//
// Flow control as the capture's: at most --window queries handed over and unanswered; while
// the window is full, queries wait in the ROS reader, whose KEEP_LAST 10 drops the oldest, as
// a ROS 2 subscriber does. A query that cannot be served is logged, counted and answered by
// nothing; the gateway goes on.
#include <cstdint>
#include <string>
#include <vector>

#include "aben/msg/messages.hpp"
#include "component/options.hpp"
#include "component/wait_for.hpp"

namespace aben::gateway {

// The image encodings served, as sensor_msgs/image_encodings names them.
inline constexpr const char* kEncodings[] = {"rgb8", "bgr8", "rgba8", "bgra8", "mono8"};

// The native query of a ROS query: the image converted to 8-bit RGB (rows read with `step`),
// the boxes as aben boxes. Throws std::invalid_argument naming the field ("FetchQuery.image.step:
// ...") for an unknown encoding, a data length other than step x height, a step too short for
// the width, a big-endian multi-byte layout, or a box that is empty or leaves the image.
msg::FetchQuery to_native_query(const msg::ros::FetchQuery& query, const std::string& run_id,
                                std::uint64_t seq, std::int64_t time_ns);

// The answer to a ROS query: its header and query id, the instruction's text, log-probability
// and model.
msg::ros::FetchInstruction to_ros_instruction(const msg::Instruction& instruction,
                                              const msg::ros::Header& header, const std::string& query_id);

// A native component's heartbeat as a ROS diagnostic entry, STALE when it is older than
// `stale_after_ns` at `now_ns`.
msg::ros::DiagnosticStatus to_diagnostic(const msg::ComponentStatus& status, std::int64_t now_ns,
                                         std::int64_t stale_after_ns);

struct GatewayConfig {
  component::CommonOptions common;  // the native side
  int ros_domain = 0;               // ROS_DOMAIN_ID
  std::string run_id;               // empty: "serve-<unix seconds>-<pid>"
  std::vector<component::WaitFor> wait_for;
  double wait_timeout_s = 120;
  std::size_t window = 32;       // queries handed over and unanswered (0: unlimited)
  double answer_timeout_s = 60;  // an unanswered query is given up after this long
  double diagnostics_period_s = 1;
  bool handle_signals = true;
};

struct GatewaySummary {
  std::uint64_t received = 0;     // ROS queries taken
  std::uint64_t served = 0;       // answered with a FetchInstruction
  std::uint64_t rejected = 0;     // could not be served (malformed), logged
  std::uint64_t unanswered = 0;   // given up after --answer-timeout
  std::uint64_t diagnostics = 0;  // DiagnosticArrays published
  std::string last_rejection;     // the last reason, naming the field
  bool interrupted = false;
};
std::string describe(const GatewaySummary& s);  // "received=20 served=20 rejected=0 ..."

// Runs until SIGINT/SIGTERM (or a stop from the node). Prints "ready run <run_id>" on stdout
// once the --wait-for components serve and the endpoints exist.
GatewaySummary run_gateway(const GatewayConfig& config);

}  // namespace aben::gateway
