aben_add_library(aben_vision
  SOURCES
    backbone.cpp
    backbone_options.cpp
    backbone_trainer.cpp
    dnn_backbone.cpp
    native_backbone.cpp
    native_cnn.cpp
    open_backbone.cpp
    preprocess.cpp
  LIBS aben_nn aben_util opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn
       nlohmann_json::nlohmann_json Threads::Threads)
# CLI11 is header-only and only backbone_options.cpp sees it: installed users need not have it.
target_link_libraries(aben_vision PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)
