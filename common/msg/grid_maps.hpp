#pragma once
// A stack of 2-D float grids of one size: the channels of a CNN feature map, or the
// per-step visual attention maps of the decoder.
#include <Eigen/Core>

namespace aben::msg {

struct GridMaps {
  int height = 0;
  int width = 0;
  Eigen::MatrixXf values;  // (maps, height * width): row k is grid k, column y * width + x

  int maps() const { return static_cast<int>(values.rows()); }
  bool empty() const { return values.size() == 0; }
  float at(int k, int y, int x) const { return values(k, y * width + x); }
  float& at(int k, int y, int x) { return values(k, y * width + x); }
};

// Throws std::invalid_argument naming `field` when values.cols() != height * width, a
// size is negative, or a value is NaN/inf. An empty stack (0 maps) is valid.
void validate(const GridMaps& g, const char* field);

}  // namespace aben::msg
