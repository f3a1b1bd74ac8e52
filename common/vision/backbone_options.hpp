#pragma once
// The command-line face of BackboneSpec, one set of options for every program that runs a
// backbone (aben-encoder, aben-train, aben-viz, aben-features), so a model trained on a
// backbone is served with the very same words:
//   --backbone FILE          native checkpoint (.ckpt) or an OpenCV DNN model (.onnx, ...)
//   --backbone-config FILE   OpenCV DNN: .prototxt / .cfg / .pbtxt
//   --backbone-layer NAME    OpenCV DNN: the layer read for crops and scene (aben-features
//                            --list-layers prints them)
//   --backbone-size N        OpenCV DNN: square input size (224)
//   --backbone-bgr           OpenCV DNN: the model expects BGR input
#include <string>
#include <vector>

#include "aben/vision/open_backbone.hpp"

namespace CLI {
class App;
}

namespace aben::vision {

struct BackboneOptionNames {
  std::string backbone_help =
      "backbone: a native checkpoint (.ckpt) or an OpenCV DNN model (default: the shipped one)";
  // Older spellings kept as aliases, e.g. {"dnn"} adds --dnn-config, --dnn-layer, --dnn-size, --dnn-bgr.
  std::vector<std::string> alias_prefixes;
};

// Adds the options above, writing into `spec` (its current path is the shown default).
void add_backbone_options(CLI::App& app, BackboneSpec& spec, const BackboneOptionNames& names = {});

}  // namespace aben::vision
