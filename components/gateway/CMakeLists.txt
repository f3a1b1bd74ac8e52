# aben-gateway: the ROS 2 face (library aben_gateway + thin main).
aben_add_library(aben_gateway
  SOURCES gateway.cpp
  LIBS aben_component aben_dds aben_msg aben_util opencv_core opencv_imgproc)
aben_add_executable(aben-gateway SOURCES main.cpp LIBS aben_gateway CLI11::CLI11)
