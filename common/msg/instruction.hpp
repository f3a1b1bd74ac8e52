#pragma once
// A generated fetching instruction with its attention. Published by aben-decoder; read by
// aben-metrics and aben-inspect.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "aben/msg/grid_maps.hpp"

namespace aben::msg {

struct Instruction {
  std::string request_id;
  std::string run_id;
  std::uint64_t seq = 0;
  std::string text;                      // detokenised instruction
  std::vector<std::string> tokens;       // subword tokens, one per step
  Eigen::MatrixXf linguistic_attention;  // (steps, N) attention weights per decoding step
  GridMaps visual_attention;             // maps = steps, (height * width) attention grid per step
  float log_prob = 0;
  std::string model_id;
  std::string worker_id;
  double encode_ms = 0;
  double decode_ms = 0;
  std::int64_t capture_time_ns = 0;
};

// Throws std::invalid_argument naming the field: empty request id, NaN/inf attention
// values, inconsistent attention grid sizes, NaN log_prob, negative or non-finite timings.
void validate(const Instruction& i);

}  // namespace aben::msg
