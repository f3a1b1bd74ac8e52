#pragma once
// Opens a backbone from the command line's description: a native checkpoint (a file ending in
// .ckpt, written by aben-backbone-train) or any model OpenCV DNN reads (everything else).
#include <filesystem>
#include <memory>
#include <string>

#include "aben/vision/backbone.hpp"

namespace aben::vision {

struct BackboneSpec {
  std::filesystem::path path;  // models/backbone.ckpt, resnet50.onnx, ...
  // OpenCV DNN only:
  std::filesystem::path config;  // .prototxt / .cfg / .pbtxt
  std::string layer;             // output layer (empty: the network's output)
  int size = 224;                // scene and crop input size
  bool bgr = false;              // the model expects BGR input
};

// Throws (nn::CheckpointError, std::runtime_error, std::invalid_argument) naming the file.
std::unique_ptr<Backbone> open_backbone(const BackboneSpec& spec);

}  // namespace aben::vision
