# aben-capture: the fetch-query publisher (library aben_capture + thin main).
aben_add_library(aben_capture
  SOURCES capture.cpp
  LIBS aben_component aben_data aben_dds aben_msg aben_util opencv_core opencv_imgproc opencv_imgcodecs
       opencv_videoio nlohmann_json::nlohmann_json)
aben_add_executable(aben-capture SOURCES main.cpp LIBS aben_capture CLI11::CLI11)
