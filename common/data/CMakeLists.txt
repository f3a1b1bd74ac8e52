aben_add_library(aben_data
  SOURCES dataset.cpp dataset_image.cpp simulated_dataset.cpp
  LIBS aben_model aben_sim aben_util opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json Threads::Threads)
