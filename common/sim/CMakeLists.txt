aben_add_library(aben_sim
  SOURCES vocabulary.cpp scene_graph.cpp referring.cpp referential.cpp instruction_writer.cpp
          paint.cpp scene_generator.cpp
  LIBS aben_util opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
