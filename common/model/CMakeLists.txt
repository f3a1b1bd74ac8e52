aben_add_library(aben_model
  SOURCES
    aben.cpp
    config.cpp
    decode.cpp
    forward.cpp
    model_file.cpp
  LIBS aben_nn nlohmann_json::nlohmann_json Eigen3::Eigen)
