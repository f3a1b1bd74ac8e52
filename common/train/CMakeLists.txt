aben_add_library(aben_train
  SOURCES io.cpp history.cpp loss_plot.cpp attention_figure.cpp
  LIBS aben_util opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen nlohmann_json::nlohmann_json)
