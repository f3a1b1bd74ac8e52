#include "aben/util/box.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace aben {
namespace {

std::string error_of(const Box& b) {
  try {
    validate_box(b, 640, 480, "target_box");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(Box, AcceptsABoxInsideTheImage) { EXPECT_EQ(error_of({0, 0, 640, 480}), ""); }

TEST(Box, RejectsNaNOutsideAndEmptyNamingTheField) {
  EXPECT_NE(
      error_of({std::numeric_limits<float>::quiet_NaN(), 0, 1, 1}).find("target_box: box has a non-finite"),
      std::string::npos);
  EXPECT_NE(error_of({600, 0, 50, 10}).find("outside the 640x480 image"), std::string::npos);
  EXPECT_NE(error_of({10, 10, 0, 5}).find("non-positive size"), std::string::npos);
}

TEST(Box, DerivedEdges) {
  const Box b{10, 20, 30, 40};
  EXPECT_EQ(b.right(), 40);
  EXPECT_EQ(b.bottom(), 60);
  EXPECT_EQ(b.area(), 1200);
  EXPECT_EQ(b.center_x(), 25);
}

}  // namespace
}  // namespace aben
