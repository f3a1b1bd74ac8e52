#include "aben/vision/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace aben::vision {

Normalization Normalization::imagenet() { return {{0.485f, 0.456f, 0.406f}, {0.229f, 0.224f, 0.225f}}; }
Normalization Normalization::unit() { return {{0.f, 0.f, 0.f}, {1.f, 1.f, 1.f}}; }
Normalization Normalization::centred() { return {{0.5f, 0.5f, 0.5f}, {0.25f, 0.25f, 0.25f}}; }

namespace {
void require_rgb8(const cv::Mat& m, const std::string& where) {
  if (m.empty()) throw std::invalid_argument(where + ": empty image");
  if (m.type() != CV_8UC3)
    throw std::invalid_argument(where + ": expected an 8-bit 3-channel image (CV_8UC3), got type " +
                                std::to_string(m.type()) + " with " + std::to_string(m.channels()) +
                                " channels");
}
}  // namespace

cv::Mat bgr_to_rgb(const cv::Mat& bgr) {
  require_rgb8(bgr, "bgr_to_rgb");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

cv::Rect box_to_rect(const Box& box, int width, int height, const std::string& field) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument(field + ": image has a non-positive size " + std::to_string(width) + "x" +
                                std::to_string(height));
  Box b = box;
  const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.w) && std::isfinite(b.h);
  if (finite && b.w > 0 && b.h > 0) {
    const float x0 = std::clamp(b.x, 0.f, static_cast<float>(width));
    const float y0 = std::clamp(b.y, 0.f, static_cast<float>(height));
    const float x1 = std::clamp(b.right(), 0.f, static_cast<float>(width));
    const float y1 = std::clamp(b.bottom(), 0.f, static_cast<float>(height));
    b = Box{x0, y0, x1 - x0, y1 - y0};
  }
  validate_box(b, width, height, field);  // non-finite, empty, or entirely outside (clamped to nothing)
  const int x0 = std::clamp(static_cast<int>(std::floor(b.x)), 0, width - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(b.y)), 0, height - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(b.right())), x0 + 1, width);
  const int y1 = std::clamp(static_cast<int>(std::ceil(b.bottom())), y0 + 1, height);
  return {x0, y0, x1 - x0, y1 - y0};
}

cv::Mat crop_box(const cv::Mat& image, const Box& box, const std::string& field) {
  if (image.empty()) throw std::invalid_argument(field + ": cannot crop an empty image");
  return image(box_to_rect(box, image.cols, image.rows, field));
}

cv::Mat resize_to(const cv::Mat& image, int width, int height) {
  if (image.empty()) throw std::invalid_argument("resize_to: empty image");
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("resize_to: non-positive target size " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (image.cols == width && image.rows == height) return image;
  const bool shrink = image.cols >= 2 * width && image.rows >= 2 * height;
  cv::Mat out;
  cv::resize(image, out, cv::Size(width, height), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

void pack_image(const cv::Mat& rgb, const Normalization& norm, nn::MatRef<float> out) {
  require_rgb8(rgb, "pack_image");
  const nn::Index pixels = static_cast<nn::Index>(rgb.rows) * rgb.cols;
  if (out.rows() != 3 || out.cols() != pixels)
    throw std::invalid_argument("pack_image: output block is " + nn::shape_of(out) + ", the " +
                                std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                                " image needs (3, " + std::to_string(pixels) + ")");
  float scale[3], offset[3];
  for (int c = 0; c < 3; ++c) {
    if (!(norm.std[c] > 0)) throw std::invalid_argument("pack_image: normalisation std must be positive");
    scale[c] = 1.f / (255.f * norm.std[c]);
    offset[c] = -norm.mean[c] / norm.std[c];
  }
  for (int y = 0; y < rgb.rows; ++y) {
    const auto* row = rgb.ptr<std::uint8_t>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      float* col = out.col(static_cast<nn::Index>(y) * rgb.cols + x).data();
      for (int c = 0; c < 3; ++c) col[c] = static_cast<float>(row[3 * x + c]) * scale[c] + offset[c];
    }
  }
}

nn::Mat<float> images_to_tensor(std::span<const cv::Mat> rgb, const InputSpec& spec) {
  const nn::Index pixels = static_cast<nn::Index>(spec.width) * spec.height;
  nn::Mat<float> out(3, pixels * static_cast<nn::Index>(rgb.size()));
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    require_rgb8(rgb[i], "images_to_tensor image " + std::to_string(i));
    pack_image(resize_to(rgb[i], spec.width, spec.height), spec.norm,
               out.middleCols(static_cast<nn::Index>(i) * pixels, pixels));
  }
  return out;
}

nn::Mat<float> crops_to_tensor(const cv::Mat& rgb, std::span<const Box> boxes, const InputSpec& spec,
                               const std::string& field) {
  require_rgb8(rgb, "crops_to_tensor");
  const nn::Index pixels = static_cast<nn::Index>(spec.width) * spec.height;
  nn::Mat<float> out(3, pixels * static_cast<nn::Index>(boxes.size()));
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const cv::Mat crop = crop_box(rgb, boxes[i], field + "[" + std::to_string(i) + "]");
    pack_image(resize_to(crop, spec.width, spec.height), spec.norm,
               out.middleCols(static_cast<nn::Index>(i) * pixels, pixels));
  }
  return out;
}

}  // namespace aben::vision
