# aben_msgs: the ROS 2 face of aben (docs/ros2.md). Build it in a ROS 2 workspace
# (colcon build --packages-select aben_msgs); aben's own build does not use this file.
cmake_minimum_required(VERSION 3.8)
project(aben_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/FetchQuery.msg"
  "msg/FetchInstruction.msg"
  DEPENDENCIES std_msgs sensor_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
