#include "aben/util/log.hpp"

#include <gtest/gtest.h>

namespace aben::log {
namespace {

TEST(Log, ClipKeepsShortValuesAndCutsLongOnesSayingTheirLength) {
  EXPECT_EQ(clip("run-a/7"), "run-a/7");
  EXPECT_EQ(clip(std::string(200, 'a')), std::string(200, 'a'));
  EXPECT_EQ(clip(std::string(201, 'a')), std::string(200, 'a') + "... (201 bytes)");
  EXPECT_EQ(clip("abcdef", 3), "abc... (6 bytes)");
}

TEST(Log, ParsesEveryLevelName) {
  EXPECT_EQ(parse_level("debug"), Level::kDebug);
  EXPECT_EQ(parse_level("info"), Level::kInfo);
  EXPECT_EQ(parse_level("warn"), Level::kWarn);
  EXPECT_EQ(parse_level("error"), Level::kError);
  EXPECT_EQ(parse_level("off"), Level::kOff);
}

TEST(Log, RejectsAnUnknownLevelWithItsName) {
  try {
    parse_level("loud");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'loud'"), std::string::npos);
  }
}

TEST(Log, FiltersBelowTheLevel) {
  set_level(Level::kError);
  testing::internal::CaptureStderr();
  info("hidden");
  error("shown ", 42);
  const std::string err = testing::internal::GetCapturedStderr();
  set_level(Level::kInfo);
  EXPECT_EQ(err.find("hidden"), std::string::npos);
  EXPECT_NE(err.find("shown 42"), std::string::npos);
}

}  // namespace
}  // namespace aben::log
