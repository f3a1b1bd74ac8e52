#pragma once
// Every DDS topic of aben, defined once: its name, its IDL type and its QoS profile. Every
// reader and writer of the components and tools takes its QoS from here (writer_qos,
// reader_qos), so a topic's delivery rules are decided in one place. See
// docs/architecture.md, "Topics".
#include <array>
#include <chrono>
#include <string>
#include <string_view>

#include "aben/dds/qos.hpp"

namespace aben::dds {

enum class QosProfile {
  // Pipeline data, every sample must arrive: reliable, KEEP_ALL, volatile. Writers block up to
  // kPipelineMaxBlocking. Readers have no resource limits: a full KEEP_ALL reader can stall a
  // reliable writer for good in Cyclone 0.10 (cyclonedds#1912, #1280). Memory is bounded by the
  // application instead: the capture keeps at most --window queries unanswered, and workers
  // cap what they hold per run (docs/reliability.md, "Flow control").
  kLossless,
  // State whose latest value matters to late joiners: reliable, transient-local, the last
  // sample per instance (component heartbeats, metric reports).
  kLatched,
  // Run markers (RUN_START / RUN_END): reliable, KEEP_ALL, transient-local with a KEEP_ALL
  // durability service. A writer's "matched" status can come before the remote reader has
  // matched the writer in turn; a volatile reader then skips what was written in that gap.
  kRunMarkers,
  // The ROS 2 face (rt/...): ROS 2's default profile, reliable, volatile, KEEP_LAST 10 on both
  // sides. A deliberate exception to KEEP_ALL: it is what ROS 2 nodes use. Behind the gateway
  // the native topics keep their guarantees.
  kRosDefault,
};

struct TopicInfo {
  std::string_view name;  // "aben/fetch_query"
  std::string_view type;  // the IDL type, "aben::FetchQuery"
  QosProfile profile;
};

namespace topics {
inline constexpr TopicInfo kFetchQuery{"aben/fetch_query", "aben::FetchQuery", QosProfile::kLossless};
inline constexpr TopicInfo kEncodedFeatures{"aben/encoded_features", "aben::EncodedFeatures",
                                            QosProfile::kLossless};
inline constexpr TopicInfo kInstruction{"aben/instruction", "aben::Instruction", QosProfile::kLossless};
inline constexpr TopicInfo kMetricReport{"aben/metric_report", "aben::MetricReport", QosProfile::kLatched};
inline constexpr TopicInfo kComponentStatus{"aben/component_status", "aben::ComponentStatus",
                                            QosProfile::kLatched};
inline constexpr TopicInfo kRunControl{"aben/run_control", "aben::RunControl", QosProfile::kRunMarkers};
inline constexpr std::array<TopicInfo, 6> kAll{kFetchQuery,   kEncodedFeatures, kInstruction,
                                               kMetricReport, kComponentStatus, kRunControl};

// The ROS 2 face (docs/ros2.md): ROS topic "/aben/fetch_query" is DDS topic
// "rt/aben/fetch_query"; the types are named as rosidl names them. Default partition only.
inline constexpr TopicInfo kRosFetchQuery{"rt/aben/fetch_query", "aben_msgs::msg::dds_::FetchQuery_",
                                          QosProfile::kRosDefault};
inline constexpr TopicInfo kRosFetchInstruction{
    "rt/aben/fetch_instruction", "aben_msgs::msg::dds_::FetchInstruction_", QosProfile::kRosDefault};
inline constexpr TopicInfo kRosDiagnostics{"rt/diagnostics", "diagnostic_msgs::msg::dds_::DiagnosticArray_",
                                           QosProfile::kRosDefault};
inline constexpr std::array<TopicInfo, 3> kRosFace{kRosFetchQuery, kRosFetchInstruction, kRosDiagnostics};
}  // namespace topics

// ROS 2's history depth of the default profile, and of the sensor-data profile.
inline constexpr std::int32_t kRosDefaultDepth = 10;
inline constexpr std::int32_t kRosSensorDataDepth = 5;

// The ROS name of a topic of the ROS face ("rt/aben/fetch_query" -> "/aben/fetch_query"); a
// native topic's own name.
std::string ros_name(const TopicInfo& topic);
bool is_ros_face(const TopicInfo& topic);

// ROS 2's sensor-data profile (best effort, volatile, KEEP_LAST 5), used by camera drivers;
// aben-gateway also reads queries with it.
Qos ros_sensor_data_qos();

// How long a pipeline writer blocks on a full reader before dds::Error TIMEOUT.
inline constexpr std::chrono::seconds kPipelineMaxBlocking{2};

// Who reads: the consumer of the data, an observer that
// must see every sample without ever throttling the writers (a worker watching its peers'
// outputs: KEEP_ALL, unbounded), or a monitor that wants the newest samples only (aben-inspect
// echo: KEEP_LAST 64 on lossless topics; state and run markers as a consumer reads them).
enum class ReaderRole { kConsumer, kObserver, kMonitor };

Qos writer_qos(const TopicInfo& topic, std::chrono::nanoseconds max_blocking = kPipelineMaxBlocking);
Qos reader_qos(const TopicInfo& topic, ReaderRole role = ReaderRole::kConsumer);

// The row of `name` (native or ROS face), nullptr for a topic that is not aben's.
const TopicInfo* find_topic(std::string_view name);

}  // namespace aben::dds
