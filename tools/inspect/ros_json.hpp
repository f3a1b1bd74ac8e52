#pragma once
// JSON views of the ROS-face messages for echo (as component/msg_json.hpp for the native ones):
// the fields of the .msg files; images summarised (bytes, FNV-1a) unless kFull (base64).
#include <nlohmann/json.hpp>

#include "aben/msg/ros.hpp"
#include "component/msg_json.hpp"

namespace aben::inspect {

nlohmann::json to_json(const msg::ros::FetchQuery& m, component::JsonDetail d);
nlohmann::json to_json(const msg::ros::FetchInstruction& m, component::JsonDetail d);
nlohmann::json to_json(const msg::ros::DiagnosticArray& m, component::JsonDetail d);

// Nanoseconds since the epoch of a ROS header's stamp.
std::int64_t stamp_ns(const msg::ros::Header& h);

}  // namespace aben::inspect
