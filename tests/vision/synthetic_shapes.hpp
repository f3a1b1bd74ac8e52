#pragma once
// Tiny synthetic data for the vision tests: coloured shapes (circle, square, triangle) in
// red, green or blue on a grey, noisy background, with their boxes and labels.
#include <opencv2/imgproc.hpp>

#include "aben/nn/rng.hpp"
#include "aben/vision/backbone_trainer.hpp"

namespace aben::vision::testing {

inline const std::vector<std::string> kShapeKinds{"circle", "square", "triangle"};
inline const std::vector<std::string> kShapeColours{"red", "green", "blue"};

// `images` images of 96x72, each with 2 shapes that do not overlap (left and right half).
inline CropSet make_shapes(int images, std::uint64_t seed) {
  nn::Rng rng(seed);
  CropSet set;
  const cv::Scalar colours[3] = {cv::Scalar(220, 30, 30), cv::Scalar(30, 200, 40), cv::Scalar(40, 50, 230)};
  for (int i = 0; i < images; ++i) {
    cv::Mat img(72, 96, CV_8UC3, cv::Scalar(128, 128, 128));
    cv::Mat noise(img.size(), CV_8UC3);
    cv::randn(noise, cv::Scalar(0, 0, 0), cv::Scalar(12, 12, 12));
    img += noise;
    for (int s = 0; s < 2; ++s) {
      const int kind = static_cast<int>(rng.below(3)), colour = static_cast<int>(rng.below(3));
      const int size = 18 + static_cast<int>(rng.below(16));
      const int x0 = s * 48 + static_cast<int>(rng.below(static_cast<std::uint64_t>(48 - size)));
      const int y0 = static_cast<int>(rng.below(static_cast<std::uint64_t>(72 - size)));
      const cv::Scalar c = colours[colour] * rng.uniform(0.8, 1.1);
      if (kind == 0) {
        cv::circle(img, {x0 + size / 2, y0 + size / 2}, size / 2, c, cv::FILLED, cv::LINE_AA);
      } else if (kind == 1) {
        cv::rectangle(img, cv::Rect(x0, y0, size, size), c, cv::FILLED);
      } else {
        std::vector<cv::Point> tri{{x0 + size / 2, y0}, {x0, y0 + size - 1}, {x0 + size - 1, y0 + size - 1}};
        cv::fillConvexPoly(img, tri, c, cv::LINE_AA);
      }
      set.examples.push_back({i,
                              Box{static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(size),
                                  static_cast<float>(size)},
                              kind, colour});
    }
    set.images.push_back(img);
  }
  return set;
}

inline NativeCnnConfig tiny_cnn() {
  return {.stem_channels = 8, .blocks = {{16, 2}, {24, 2}, {24, 1}}, .scene_size = 48, .crop_size = 32};
}

}  // namespace aben::vision::testing
