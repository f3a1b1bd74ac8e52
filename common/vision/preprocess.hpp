#pragma once
// Image preprocessing for the backbones: crop a box, resize, normalise, pack into the nn layout.
//
// Colour order, stated once: every function of aben::vision takes and returns RGB images
// (CV_8UC3, channel 0 = red). The data set loader (cv::imread) gives BGR: convert it ONCE with
// bgr_to_rgb() at the edge. A model that wants BGR input (Caffe models) says so in its own
// config (DnnBackboneConfig::bgr_input) and the backbone swaps the channels itself.
//
// Tensor layout: an image becomes 3 rows (R, G, B) x H*W columns, column y*W + x, values
// (pixel / 255 - mean[c]) / std[c]; a batch of B images is (3, H*W*B), column b*H*W + y*W + x
// (the nn core's feature-map layout, common/nn/tensor.hpp).
#include <array>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "aben/nn/tensor.hpp"
#include "aben/util/box.hpp"

namespace aben::vision {

// Per-channel mean and standard deviation on the [0, 1] scale, in RGB order.
struct Normalization {
  std::array<float, 3> mean{0.f, 0.f, 0.f};
  std::array<float, 3> std{1.f, 1.f, 1.f};

  // torchvision's ImageNet statistics: mean (0.485, 0.456, 0.406), std (0.229, 0.224, 0.225).
  static Normalization imagenet();
  // x / 255 (mean 0, std 1).
  static Normalization unit();
  // (x / 255 - 0.5) / 0.25: centred, roughly unit variance; the native CNN's default.
  static Normalization centred();
  friend bool operator==(const Normalization&, const Normalization&) = default;
};

// How an input image becomes a tensor: resized to width x height (bilinear, or area when
// shrinking by more than 2x), then normalised.
struct InputSpec {
  int width = 224;
  int height = 224;
  Normalization norm = Normalization::imagenet();
  nn::Spatial spatial() const { return {height, width}; }
  friend bool operator==(const InputSpec&, const InputSpec&) = default;
};

// BGR (cv::imread) -> RGB, or back (the same swap). Throws std::invalid_argument unless CV_8UC3.
cv::Mat bgr_to_rgb(const cv::Mat& bgr);

// Integer pixel rectangle covering `box` after clamping it to the image: [floor(x), ceil(right))
// x [floor(y), ceil(bottom)). The box is first clamped to [0, W] x [0, H], then checked with
// aben::validate_box, so a box partly outside is cut and a box entirely outside, empty or
// non-finite throws std::invalid_argument naming `field`.
cv::Rect box_to_rect(const Box& box, int width, int height, const std::string& field);

// The pixels of `box` (a view into `image`, no copy; clone() to keep it). Throws as box_to_rect.
cv::Mat crop_box(const cv::Mat& image, const Box& box, const std::string& field);

// Resizes to width x height (cv::INTER_AREA when shrinking by 2x or more, else INTER_LINEAR).
// Throws std::invalid_argument for an empty image or a non-positive size.
cv::Mat resize_to(const cv::Mat& image, int width, int height);

// Writes the normalised RGB pixels of `rgb` (CV_8UC3, exactly spec size) into `out`
// (3, width*height), column y*W + x. Throws std::invalid_argument on a wrong type or size.
void pack_image(const cv::Mat& rgb, const Normalization& norm, nn::MatRef<float> out);

// Resizes each RGB image to the spec and packs the batch: (3, H*W*B).
nn::Mat<float> images_to_tensor(std::span<const cv::Mat> rgb, const InputSpec& spec);

// Crops each box of one RGB image (validated as box_to_rect, field "<field>[i]"), resizes and
// packs: (3, H*W*B).
nn::Mat<float> crops_to_tensor(const cv::Mat& rgb, std::span<const Box> boxes, const InputSpec& spec,
                               const std::string& field = "box");

}  // namespace aben::vision
