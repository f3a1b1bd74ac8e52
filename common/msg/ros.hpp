#pragma once
// The messages of aben's ROS 2 face (ros/aben_msgs, docs/ros2.md), as plain C++: the fields
// of the .msg files, nothing added. aben-gateway turns a FetchQuery into the native
// msg::FetchQuery and the native msg::Instruction into a FetchInstruction.
#include <cstdint>
#include <string>
#include <vector>

namespace aben::msg::ros {

struct Time {  // builtin_interfaces/Time
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

struct Header {  // std_msgs/Header
  Time stamp;
  std::string frame_id;
};

struct Image {  // sensor_msgs/Image
  Header header;
  std::uint32_t height = 0, width = 0;
  std::string encoding;  // "rgb8", "bgr8", "rgba8", "bgra8", "mono8", ...
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;  // bytes per row
  std::vector<std::uint8_t> data;
};

struct RegionOfInterest {  // sensor_msgs/RegionOfInterest
  std::uint32_t x_offset = 0, y_offset = 0, height = 0, width = 0;
  bool do_rectify = false;
};

struct FetchQuery {  // aben_msgs/FetchQuery
  Header header;
  std::string query_id;
  Image image;
  RegionOfInterest target;
  RegionOfInterest source;
};

struct FetchInstruction {  // aben_msgs/FetchInstruction
  Header header;           // the query's header, unchanged
  std::string query_id;
  std::string instruction;
  float log_probability = 0;
  std::string model_id;
};

struct KeyValue {  // diagnostic_msgs/KeyValue
  std::string key, value;
};

enum class DiagnosticLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };

struct DiagnosticStatus {  // diagnostic_msgs/DiagnosticStatus
  DiagnosticLevel level = DiagnosticLevel::kOk;
  std::string name, message, hardware_id;
  std::vector<KeyValue> values;
};

struct DiagnosticArray {  // diagnostic_msgs/DiagnosticArray
  Header header;
  std::vector<DiagnosticStatus> status;
};

// A ROS time from nanoseconds since the epoch.
inline Time time_from_ns(std::int64_t ns) {
  Time t;
  t.sec = static_cast<std::int32_t>(ns / 1'000'000'000);
  t.nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000);
  return t;
}

}  // namespace aben::msg::ros
