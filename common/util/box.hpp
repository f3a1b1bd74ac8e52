#pragma once
// An axis-aligned box in image pixels: (x, y) is the top-left corner, (w, h) the size.
// The one box type of aben, shared by the simulator, the data set, the DDS converters,
// cropping and the relation features.
#include <cmath>
#include <stdexcept>
#include <string>

namespace aben {

struct Box {
  float x = 0, y = 0, w = 0, h = 0;

  float right() const { return x + w; }
  float bottom() const { return y + h; }
  float area() const { return w * h; }
  float center_x() const { return x + 0.5f * w; }
  float center_y() const { return y + 0.5f * h; }
  friend bool operator==(const Box&, const Box&) = default;
};

// Throws std::invalid_argument naming `field` when the box has a non-finite value, a
// non-positive size, or leaves the image [0, width] x [0, height].
inline void validate_box(const Box& b, int width, int height, const std::string& field) {
  if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.w) || !std::isfinite(b.h))
    throw std::invalid_argument(field + ": box has a non-finite coordinate");
  if (b.w <= 0 || b.h <= 0)
    throw std::invalid_argument(field + ": box has a non-positive size (" + std::to_string(b.w) + " x " +
                                std::to_string(b.h) + ")");
  if (b.x < 0 || b.y < 0 || b.right() > static_cast<float>(width) || b.bottom() > static_cast<float>(height))
    throw std::invalid_argument(field + ": box [" + std::to_string(b.x) + ", " + std::to_string(b.y) + ", " +
                                std::to_string(b.w) + ", " + std::to_string(b.h) + "] is outside the " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
}

}  // namespace aben
