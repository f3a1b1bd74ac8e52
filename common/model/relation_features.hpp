#pragma once
// The relation features x_rel of the paper (Eq. 2): for each pair (l, m) in
// (target, source), (target, image), (source, image)
//   r_{l/m} = [x_l / W_m, y_l / H_m, w_l / W_m, h_l / H_m, w_l h_l / (W_m H_m)]
// giving 15 values. (x, y) is a box's top-left corner. For target/source, x_l and y_l are
// taken relative to the source's origin: x = x_targ - x_src, y = y_targ - y_src; for the
// image the origin is the image's top-left corner (0, 0).
// Layout: [0..4] target/source, [5..9] target/image, [10..14] source/image.
#include <array>
#include <vector>

#include "aben/util/box.hpp"

namespace aben::model {

inline constexpr int kRelationDim = 15;
using RelationFeatures = std::array<float, kRelationDim>;

// Throws std::invalid_argument when the source or the image has a non-positive size.
RelationFeatures relation_features(const Box& target, const Box& source, int image_width, int image_height);

// Per-dimension mean and standard deviation (population, ddof 0). A dimension whose std is
// below 1e-8 is stored with std 1 so standardising leaves it centred, never divides by 0.
struct RelationStats {
  RelationFeatures mean{};
  RelationFeatures std{};
  friend bool operator==(const RelationStats&, const RelationStats&) = default;
};

// Throws std::invalid_argument on an empty list.
RelationStats compute_relation_stats(const std::vector<RelationFeatures>& features);
// (x - mean) / std per dimension.
RelationFeatures standardise(const RelationFeatures& x, const RelationStats& stats);

}  // namespace aben::model
