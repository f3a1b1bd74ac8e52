#pragma once
// The MCAP Schema texts and Channel metadata of aben's topics (docs/components.md, "Recording to
// MCAP"):
//   native topics (aben/fetch_query, ...): schema encoding "omgidl", named by the IDL type
//     ("aben::FetchQuery"); the text is the type's file of idl/ with each #include inlined once
//     and the preprocessor lines dropped, one self-contained IDL text as Foxglove parses it;
//   ROS-face topics (/aben/fetch_query, ...): encoding "ros2msg", named "aben_msgs/msg/FetchQuery";
//     the text is rosbag2's: the type's .msg, then for each dependency, depth first and each once,
//     "\n", a line of 80 '=', "MSG: pkg/Name" and the dependency's .msg.
// The source files are compiled in (embedded_schema_files, written by CMakeLists.txt).
#include <map>
#include <string>
#include <string_view>

#include "aben/dds/qos.hpp"

namespace aben::inspect {

// "idl/fetch_query.idl", "idl/ros/std_msgs.idl", "msg/aben_msgs/FetchQuery", "msg/std_msgs/Header"
// -> the file's text.
const std::map<std::string, std::string>& embedded_schema_files();

// "aben::FetchQuery" -> the self-contained IDL text; std::invalid_argument for a type of no file.
std::string omgidl_schema(std::string_view idl_type);
// "aben_msgs/msg/FetchQuery" (or "aben_msgs/FetchQuery") -> the concatenated .msg text;
// std::invalid_argument naming the missing definition.
std::string ros2msg_schema(std::string_view ros_type);
// The ROS 2 name of a type as rosidl maps it to DDS: "aben_msgs::msg::dds_::FetchQuery_" ->
// "aben_msgs/msg/FetchQuery".
std::string ros_type_of(std::string_view dds_type);

// The Channel metadata "offered_qos_profiles" that rosbag2 writes and `ros2 bag play` reads: a
// YAML list with the one writer QoS `qos`, in rosbag2's integer form (history 1 = keep last,
// 2 = keep all; reliability 1 = reliable, 2 = best effort; durability 1 = transient local,
// 2 = volatile; liveliness 1 = automatic; zero durations = the defaults).
std::string offered_qos_profiles(const dds::Qos& qos);

}  // namespace aben::inspect
