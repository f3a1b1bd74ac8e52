// The schema texts of aben-inspect's MCAP files: self-contained IDL for the native topics,
// rosbag2's .msg concatenation for the ROS face, and rosbag2's QoS YAML.
#include "inspect/mcap_schemas.hpp"

#include <gtest/gtest.h>

#include <string>

#include "aben/dds/topics.hpp"

namespace aben::inspect {
namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(OmgidlSchema, EveryNativeTypeIsOneTextWithItsIncludesInlinedOnce) {
  for (const auto& row : dds::topics::kAll) {
    const std::string idl = omgidl_schema(row.type);
    const std::string name(row.type.substr(row.type.rfind("::") + 2));
    EXPECT_NE(idl.find("struct " + name + " {"), std::string::npos) << row.type;
    EXPECT_NE(idl[0], '#') << row.type;
    EXPECT_EQ(idl.find("\n#"), std::string::npos) << row.type << ": a preprocessor line is left\n" << idl;
  }
  const std::string query = omgidl_schema("aben::FetchQuery");
  EXPECT_EQ(count_of(query, "struct Image {"), 1u);  // from common.idl, inlined before its use
  EXPECT_LT(query.find("struct Image {"), query.find("struct FetchQuery {"));
  EXPECT_THROW(omgidl_schema("aben::NoSuchType"), std::invalid_argument);
}

TEST(Ros2msgSchema, IsRosbag2sConcatenationDepthFirst) {
  const std::string text = ros2msg_schema("diagnostic_msgs/msg/DiagnosticArray");
  const std::string rule = "\n" + std::string(80, '=') + "\n";
  // Its own text first, then each dependency once, in the order rosbag2 meets them.
  EXPECT_EQ(text.rfind("# This message is used to send diagnostic information", 0), 0u) << text;
  const auto header = text.find(rule + "MSG: std_msgs/Header\n");
  const auto time = text.find(rule + "MSG: builtin_interfaces/Time\n");
  const auto status = text.find(rule + "MSG: diagnostic_msgs/DiagnosticStatus\n");
  const auto key_value = text.find(rule + "MSG: diagnostic_msgs/KeyValue\n");
  ASSERT_NE(header, std::string::npos) << text;
  ASSERT_NE(key_value, std::string::npos) << text;
  EXPECT_LT(header, time);
  EXPECT_LT(time, status);
  EXPECT_LT(status, key_value);
  EXPECT_EQ(count_of(text, "MSG: "), 4u);
  EXPECT_NE(text.find("int32 sec\n"), std::string::npos);
  EXPECT_EQ(ros2msg_schema("diagnostic_msgs/DiagnosticArray"), text);  // the short form too
  EXPECT_THROW(ros2msg_schema("nope_msgs/msg/Nothing"), std::invalid_argument);
}

TEST(Ros2msgSchema, RosTypeNamesFromTheirDdsNames) {
  EXPECT_EQ(ros_type_of("aben_msgs::msg::dds_::FetchQuery_"), "aben_msgs/msg/FetchQuery");
  EXPECT_EQ(ros_type_of("diagnostic_msgs::msg::dds_::DiagnosticArray_"),
            "diagnostic_msgs/msg/DiagnosticArray");
}

TEST(OfferedQosProfiles, InRosbag2sIntegerForm) {
  const std::string keep_last = offered_qos_profiles(dds::qos_reliable_keep_last(10));
  EXPECT_EQ(keep_last.rfind("- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n", 0), 0u)
      << keep_last;
  EXPECT_NE(keep_last.find("  avoid_ros_namespace_conventions: false"), std::string::npos);
  const std::string latched = offered_qos_profiles(dds::qos_transient_local(1));
  EXPECT_NE(latched.find("  durability: 1\n"), std::string::npos) << latched;
  const std::string all = offered_qos_profiles(dds::qos_reliable_keep_all());
  EXPECT_EQ(all.rfind("- history: 2\n", 0), 0u) << all;
}

}  // namespace
}  // namespace aben::inspect
