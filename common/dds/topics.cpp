#include "aben/dds/topics.hpp"

namespace aben::dds {

namespace {
constexpr std::int32_t kMonitorDepth = 64;
}

Qos writer_qos(const TopicInfo& topic, std::chrono::nanoseconds max_blocking) {
  switch (topic.profile) {
    case QosProfile::kLossless:
      return qos_reliable_keep_all(max_blocking);
    case QosProfile::kLatched:
      return qos_transient_local(1);
    case QosProfile::kRunMarkers:
      return qos_reliable_keep_all_transient_local();
    case QosProfile::kRosDefault:
      return qos_reliable_keep_last(kRosDefaultDepth);
  }
  return qos_reliable_keep_all(max_blocking);
}

Qos reader_qos(const TopicInfo& topic, ReaderRole role) {
  switch (topic.profile) {
    case QosProfile::kLossless:
      if (role == ReaderRole::kMonitor) return qos_reliable_keep_last(kMonitorDepth);
      return qos_reliable_keep_all(kDefaultMaxBlockingTime);
    case QosProfile::kLatched:
      return qos_transient_local(1);
    case QosProfile::kRunMarkers:
      return qos_reliable_keep_all_transient_local();
    case QosProfile::kRosDefault:
      return qos_reliable_keep_last(kRosDefaultDepth);
  }
  return qos_reliable_keep_all();
}

const TopicInfo* find_topic(std::string_view name) {
  for (const auto& t : topics::kAll)
    if (t.name == name) return &t;
  for (const auto& t : topics::kRosFace)
    if (t.name == name) return &t;
  return nullptr;
}

bool is_ros_face(const TopicInfo& topic) { return topic.profile == QosProfile::kRosDefault; }

std::string ros_name(const TopicInfo& topic) {
  constexpr std::string_view kPrefix = "rt";
  if (is_ros_face(topic) && topic.name.substr(0, kPrefix.size()) == kPrefix)
    return std::string(topic.name.substr(kPrefix.size()));
  return std::string(topic.name);
}

Qos ros_sensor_data_qos() { return qos_best_effort_sensor(kRosSensorDataDepth); }

}  // namespace aben::dds
