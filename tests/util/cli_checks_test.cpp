#include "aben/util/cli_checks.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

namespace aben::util {
namespace {

// Parses `--value TEXT` into an option of type T checked by finite_in(lo, hi); true when accepted.
template <typename T>
bool accepted(const std::string& text, double lo, double hi) {
  CLI::App app;
  T value{};
  app.add_option("--value", value)->check(finite_in(lo, hi));
  std::vector<std::string> args{text, "--value"};  // CLI11 reads the vector from its back
  try {
    app.parse(args);
    return true;
  } catch (const CLI::ParseError&) {
    return false;
  }
}

TEST(FiniteIn, AcceptsFiniteNumbersInRangeAndRefusesNanInfinitiesAndNegativesForCounts) {
  EXPECT_TRUE(accepted<double>("0.5", 0, 1));
  EXPECT_TRUE(accepted<double>("0", 0, 1));
  EXPECT_FALSE(accepted<double>("nan", 0, 1));
  EXPECT_FALSE(accepted<double>("inf", 0, 1e300));
  EXPECT_FALSE(accepted<double>("-0.1", 0, 1));
  EXPECT_FALSE(accepted<double>("two", 0, 1));
  EXPECT_TRUE(accepted<std::size_t>("12", 0, 1e9));
  EXPECT_FALSE(accepted<std::size_t>("-1", 0, 1e9));  // would wrap to 2^64 - 1 unchecked
  EXPECT_FALSE(accepted<int>("100000", 1, 64));
}

}  // namespace
}  // namespace aben::util
