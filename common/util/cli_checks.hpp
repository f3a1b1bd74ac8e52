#pragma once
// Range checks for numeric command-line options. CLI11's own (CLI::Range, PositiveNumber) let NaN
// through, since NaN compares false, and an unsigned option may wrap a negative number, so these
// read the text as a finite double first. Header-only: a program that includes it links CLI11.
#include <CLI/CLI.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace aben::util {

// A finite number in [lo, hi].
inline CLI::Validator finite_in(double lo, double hi = std::numeric_limits<double>::max()) {
  auto bound = [](double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  };
  const std::string range = hi == std::numeric_limits<double>::max()
                                ? ">= " + bound(lo)
                                : "in [" + bound(lo) + ", " + bound(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v))
          return "'" + text + "' is not a finite number";
        if (v < lo || v > hi) return text + " is not " + range;
        return {};
      },
      "NUMBER " + range);
}

}  // namespace aben::util
