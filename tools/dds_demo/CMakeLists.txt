# The DDS demo: aben-demo-pub / aben-demo-sub over a small library the tests also use.
aben_add_library(aben_dds_demo
  SOURCES demo.cpp
  LIBS aben_dds aben_msg aben_util opencv_core opencv_imgproc)
target_include_directories(aben_dds_demo PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

aben_add_executable(aben-demo-pub SOURCES pub_main.cpp LIBS aben_dds_demo aben_util CLI11::CLI11)
aben_add_executable(aben-demo-sub SOURCES sub_main.cpp LIBS aben_dds_demo aben_util CLI11::CLI11)
