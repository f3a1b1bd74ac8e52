aben_add_library(aben_model
  SOURCES
    aben.cpp
    config.cpp
    decode.cpp
    listener.cpp
    neighbourhood.cpp
    forward.cpp
    model_bundle.cpp
    model_file.cpp
    relation_features.cpp
  LIBS aben_nn aben_text aben_util nlohmann_json::nlohmann_json Eigen3::Eigen)
