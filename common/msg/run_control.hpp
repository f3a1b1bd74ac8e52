#pragma once
// Run start and end-of-run markers, published by aben-capture.
#include <cstdint>
#include <string>

namespace aben::msg {

enum class RunControlKind { kStart, kEnd };

struct RunControl {
  std::string run_id;
  RunControlKind kind = RunControlKind::kStart;
  std::uint32_t query_count = 0;  // kEnd: queries published; kStart: planned (0 if unknown)
  std::string description;
  std::int64_t time_ns = 0;
};

// Throws std::invalid_argument naming the field when the run id is empty.
void validate(const RunControl& r);

}  // namespace aben::msg
