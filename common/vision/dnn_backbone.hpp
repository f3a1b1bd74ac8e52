#pragma once
// A Backbone over a user's model file read by OpenCV DNN (cv::dnn::readNet: ONNX, Caffe,
// TensorFlow, Darknet, ...), cut at a named layer — how to run the paper's ImageNet ResNet-50
// when its weights are available.
//
// Preprocessing is aben's (preprocess.hpp): resize to scene_size / crop_size (default 224, as
// the paper), normalise with `norm` (default ImageNet mean/std, torchvision's convention), NCHW
// float blob; bgr_input = true swaps to BGR for models trained on BGR (Caffe).
// The layer's output blob (B, C, h, w) becomes the (C, h*w*B) map; a 2-D output (B, C) is a
// 1x1 map. Layer names are OpenCV's (list them with layer_names()): for ONNX, "onnx_node!" + the
// node's name. ResNet-50 from tools/export_resnet50.py: "onnx_node!/layer4/layer4.0/relu_1/Relu"
// (512 x 7 x 7 at 224x224, the paper's reading; docs/architecture.md, "Vision").
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "aben/vision/backbone.hpp"

namespace aben::vision {

struct DnnBackboneConfig {
  std::filesystem::path model;   // .onnx, .caffemodel, .pb, .weights, ...
  std::filesystem::path config;  // .prototxt, .pbtxt, .cfg (empty when the model holds it)
  std::string layer;             // output layer; empty = the network's (last) output
  int scene_size = 224;
  int crop_size = 224;
  Normalization norm = Normalization::imagenet();
  bool bgr_input = false;
  std::string name = "dnn";  // first part of id()
};

class DnnBackbone : public Backbone {
 public:
  // Reads the network and probes the layer's output shape at both input sizes. Throws
  // std::runtime_error naming the file when it is missing or OpenCV cannot read it, and
  // std::invalid_argument naming the layer when the network has no such layer.
  explicit DnnBackbone(const DnnBackboneConfig& config);

  // "<name>:<model file name>:<layer>@<hash of the model and config bytes, layer, sizes, norm>".
  std::string id() const override { return id_; }
  nn::Index channels() const override { return channels_; }
  const InputSpec& input_spec(InputKind kind) const override {
    return kind == InputKind::kScene ? scene_spec_ : crop_spec_;
  }
  nn::Spatial map_size(InputKind kind) const override {
    return kind == InputKind::kScene ? scene_map_ : crop_map_;
  }
  Features forward_tensor(const nn::Mat<float>& x, InputKind kind) override;

  std::vector<std::string> layer_names() const;
  const DnnBackboneConfig& config() const { return config_; }

 private:
  cv::Mat run(const nn::Mat<float>& x, const InputSpec& spec);

  DnnBackboneConfig config_;
  InputSpec scene_spec_, crop_spec_;
  mutable cv::dnn::Net net_;
  std::string output_;  // resolved layer name
  nn::Index channels_ = 0;
  nn::Spatial scene_map_, crop_map_;
  std::string id_;
};

}  // namespace aben::vision
