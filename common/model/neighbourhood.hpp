#pragma once
// What stands around the target, read off the scene map (beyond the paper; issue #15): the map's
// mean over its cells, then the cell under the target's centre and its left, right, upper and
// lower neighbours (clamped at the border), each a column of the (channels, h*w) map (row-major
// cells). It is where a twin of the target or a landmark of its references would show. The
// listener reads it, and a model with AbenConfig::neighbourhood gets it in x_f.
#include <Eigen/Core>

#include "aben/model/relation_features.hpp"

namespace aben::model {

inline constexpr int kNeighbourhoodCells = 6;  // mean, centre, left, right, above, below

// The cell (y * map_w + x) under the target's centre shifted by (dx, dy) cells, clamped to the
// map; the centre comes from the raw x_rel's target/image part ([5..8]: x, y, w, h as fractions).
int target_cell(const RelationFeatures& raw_relation, int map_h, int map_w, int dx = 0, int dy = 0);

// (kNeighbourhoodCells * channels) values. Throws std::invalid_argument when the map does not have
// map_h * map_w columns or x_rel is not finite.
Eigen::VectorXf neighbourhood_features(const Eigen::Ref<const Eigen::MatrixXf>& scene, int map_h, int map_w,
                                       const RelationFeatures& raw_relation);

}  // namespace aben::model
