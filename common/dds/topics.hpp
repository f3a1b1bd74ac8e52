#pragma once
// Every DDS topic of aben, defined once: its name, its IDL type and its QoS profile. Every
// reader and writer of the components and tools takes its QoS from here (writer_qos,
// reader_qos), so a topic's delivery rules are decided in one place. See
// docs/architecture.md, "Topics".
#include <array>
#include <chrono>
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
}  // namespace topics

// How long a pipeline writer blocks on a full reader before dds::Error TIMEOUT.
inline constexpr std::chrono::seconds kPipelineMaxBlocking{2};

// Who reads: the consumer of the data, an observer that
// must see every sample without ever throttling the writers (a worker watching its peers'
// outputs: KEEP_ALL, unbounded), or a monitor that wants the newest samples only (aben-inspect
// echo: KEEP_LAST 64 on lossless topics; state and run markers as a consumer reads them).
enum class ReaderRole { kConsumer, kObserver, kMonitor };

Qos writer_qos(const TopicInfo& topic, std::chrono::nanoseconds max_blocking = kPipelineMaxBlocking);
Qos reader_qos(const TopicInfo& topic, ReaderRole role = ReaderRole::kConsumer);

// The row of `name`, nullptr for a topic that is not aben's.
const TopicInfo* find_topic(std::string_view name);

}  // namespace aben::dds
