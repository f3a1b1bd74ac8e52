#include "aben/model/neighbourhood.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace aben::model {

int target_cell(const RelationFeatures& raw, int map_h, int map_w, int dx, int dy) {
  // Clamped as floats first: x_rel comes from the wire, and a huge value (or a NaN: fmin/fmax drop
  // it) must not reach the int conversion.
  auto index = [](float centre, int cells, int shift) {
    const float at = std::fmax(
        0.0f, std::fmin(std::floor(centre * static_cast<float>(cells)), static_cast<float>(cells - 1)));
    return std::clamp(static_cast<int>(at) + shift, 0, cells - 1);
  };
  const int x = index(raw[5] + 0.5f * raw[7], map_w, dx);
  const int y = index(raw[6] + 0.5f * raw[8], map_h, dy);
  return y * map_w + x;
}

Eigen::VectorXf neighbourhood_features(const Eigen::Ref<const Eigen::MatrixXf>& scene, int map_h, int map_w,
                                       const RelationFeatures& raw) {
  if (map_h <= 0 || map_w <= 0 || scene.cols() != static_cast<Eigen::Index>(map_h) * map_w)
    throw std::invalid_argument("neighbourhood: the scene map has " + std::to_string(scene.cols()) +
                                " cells, not " + std::to_string(map_h) + " x " + std::to_string(map_w));
  for (float v : raw)
    if (!std::isfinite(v)) throw std::invalid_argument("neighbourhood: x_rel has a non-finite value");
  const Eigen::Index c = scene.rows();
  Eigen::VectorXf out(kNeighbourhoodCells * c);
  out.head(c) = scene.rowwise().mean();
  Eigen::Index at = c;
  for (const auto& [dx, dy] : {std::pair{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
    out.segment(at, c) = scene.col(target_cell(raw, map_h, map_w, dx, dy));
    at += c;
  }
  return out;
}

}  // namespace aben::model
