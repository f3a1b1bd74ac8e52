#pragma once
// Caption metrics of one run (running or final). Published by aben-metrics.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace aben::msg {

struct MetricReport {
  std::string run_id;
  std::uint32_t sample_count = 0;    // instructions scored
  std::uint32_t expected_count = 0;  // from RunControl RUN_END, 0 when unknown
  std::uint32_t rejected_count = 0;
  std::array<double, 4> bleu{};  // BLEU-1 .. BLEU-4
  double rouge_l = 0;
  double meteor = 0;
  double cider = 0;
  std::optional<double> referential_success;  // in [0, 1]; empty when no scene graphs
  bool final_report = false;
  std::string model_id;
  std::int64_t report_time_ns = 0;
};

// Throws std::invalid_argument naming the field: empty run id, a non-finite or negative
// score, a referential success outside [0, 1].
void validate(const MetricReport& r);

}  // namespace aben::msg
