# aben_features: the backbone features of a data set, above both the backbones (vision) and the
# data set (data): the feature cache and the labelled crop sets of backbone pre-training.
aben_add_library(aben_features
  SOURCES feature_cache.cpp dataset_crops.cpp
  LIBS aben_vision aben_data aben_nn aben_util opencv_core opencv_imgproc nlohmann_json::nlohmann_json
       Threads::Threads)
