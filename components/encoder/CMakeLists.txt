# aben-encoder: backbone features and x_rel of each fetch query (library aben_encoder + thin main).
aben_add_library(aben_encoder
  SOURCES encoder.cpp
  LIBS aben_component aben_vision aben_model aben_dds aben_msg aben_util opencv_core opencv_imgproc)
aben_add_executable(aben-encoder SOURCES main.cpp LIBS aben_encoder CLI11::CLI11)
