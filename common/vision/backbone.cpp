#include "aben/vision/backbone.hpp"

#include <cstdio>

namespace aben::vision {

const char* input_kind_name(InputKind kind) { return kind == InputKind::kScene ? "scene" : "crop"; }

Features Backbone::forward(std::span<const cv::Mat> rgb, InputKind kind) {
  return forward_tensor(images_to_tensor(rgb, input_spec(kind)), kind);
}

Features Backbone::forward_crops(const cv::Mat& rgb, std::span<const Box> boxes, const std::string& field) {
  return forward_tensor(crops_to_tensor(rgb, boxes, input_spec(InputKind::kCrop), field), InputKind::kCrop);
}

}  // namespace aben::vision
