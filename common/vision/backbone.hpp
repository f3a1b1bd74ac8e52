#pragma once
// The one interface of aben's image backbones (the paper's ResNet-50 cut at its 36th layer,
// Sections IV-C and V-B): an RGB image of any size becomes
//   * a feature map  (C, h*w)  — channels are rows, column y*w + x (the nn core's layout), and
//   * a pooled vector (C)      — the global average of the map (the paper's GAP + flatten).
// Scenes (x_v -> v_f, the visual attention branch) and crops (x_targ, x_src -> the encoder)
// may use different input sizes, so every call says which kind of input it gets.
//
// Batched calls take B images and return (C, h*w*B) and (C, B), sample b in columns
// b*h*w .. (b+1)*h*w - 1 and column b. Images are RGB CV_8UC3 (see preprocess.hpp); a
// backbone resizes and normalises them itself.
//
// id() names the features a backbone produces: "<name>@<16 hex digits of a weights hash>".
// Two backbones with the same id give the same features; the feature cache keys on it.
// Backbones are not thread-safe: one thread calls forward at a time (each call may use every
// core through BLAS / OpenCV).
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "aben/nn/tensor.hpp"
#include "aben/util/box.hpp"
#include "aben/vision/preprocess.hpp"

namespace aben::vision {

enum class InputKind { kScene, kCrop };
const char* input_kind_name(InputKind kind);  // "scene", "crop"

struct Features {
  nn::Mat<float> map;     // (C, h*w*B)
  nn::Spatial size;       // h, w of one sample's map
  nn::Mat<float> pooled;  // (C, B) global average of each sample's map
  nn::Index batch() const { return pooled.cols(); }
  // Sample b's map (C, h*w).
  nn::Mat<float> map_of(nn::Index b) const { return map.middleCols(b * size.pixels(), size.pixels()); }
};

class Backbone {
 public:
  virtual ~Backbone() = default;

  virtual std::string id() const = 0;
  virtual nn::Index channels() const = 0;
  // Preprocessing (size, normalisation) of each input kind.
  virtual const InputSpec& input_spec(InputKind kind) const = 0;
  // Map size (h, w) for one input of `kind`.
  virtual nn::Spatial map_size(InputKind kind) const = 0;

  // Features of already preprocessed images: x (3, H*W*B) packed with input_spec(kind).
  virtual Features forward_tensor(const nn::Mat<float>& x, InputKind kind) = 0;

  // RGB images of any size -> features. Throws std::invalid_argument on a non-RGB8 image.
  Features forward(std::span<const cv::Mat> rgb, InputKind kind);
  Features forward(const cv::Mat& rgb, InputKind kind) {
    return forward(std::span<const cv::Mat>(&rgb, 1), kind);
  }
  // Crops of the boxes of one RGB image -> features (kCrop input); boxes are validated with
  // aben::validate_box after clamping, errors name "<field>[i]".
  Features forward_crops(const cv::Mat& rgb, std::span<const Box> boxes, const std::string& field = "box");
};

}  // namespace aben::vision
