# aben_msg: the domain message types (cv::Mat, Eigen, aben::Box), no DDS.
aben_add_library(aben_msg
  SOURCES validate.cpp
  LIBS aben_util Eigen3::Eigen opencv_core)
