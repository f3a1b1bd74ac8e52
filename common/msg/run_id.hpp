#pragma once
// What a run id may be. It names a folder of aben-metrics' output (<out>/<run_id>/) and prefixes
// every request id of the run, so it is short and from a safe alphabet: 1 to 128 characters of
// [A-Za-z0-9._-], and never "." or "..".
#include <cstddef>
#include <string_view>

namespace aben::msg {

inline constexpr std::size_t kMaxRunIdLength = 128;

// Throws std::invalid_argument starting with `field` and saying what is wrong (the value is
// quoted, cut to 40 characters).
void validate_run_id(std::string_view run_id, const char* field);

}  // namespace aben::msg
