#pragma once
// The encoder's output for one fetch query. Published by aben-encoder; read by aben-decoder.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "aben/msg/grid_maps.hpp"
#include "aben/util/box.hpp"

namespace aben::msg {

inline constexpr int kRelationFeatureCount = 15;  // x_rel of the paper

struct EncodedFeatures {
  std::string request_id;
  std::string run_id;
  std::uint64_t seq = 0;
  int image_width = 0;  // of the query image
  int image_height = 0;
  Box target;  // the query's boxes, passed through
  Box source;
  Eigen::VectorXf target_feature;  // (D_t) pooled CNN feature of the target crop
  Eigen::VectorXf source_feature;  // (D_s) pooled CNN feature of the source crop
  Eigen::VectorXf x_rel;           // (15) relation features
  GridMaps scene;                  // channels x (height * width) scene feature map
  std::string backbone_id;
  std::string worker_id;
  double encode_ms = 0;
  std::int64_t capture_time_ns = 0;
};

// Throws std::invalid_argument naming the field: empty request id, image size not
// positive, a box outside the image, x_rel not 15 values, a non-finite value anywhere,
// or a scene map whose size is not maps * height * width.
void validate(const EncodedFeatures& f);

}  // namespace aben::msg
