#include "aben/model/neighbourhood.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "test_util.hpp"

namespace aben::model {
namespace {

using testing::target_box;

TEST(Neighbourhood, TargetCellFollowsTheBoxCentreAndClampsAtTheBorder) {
  // A 3 x 4 map: the centre (0.3, 0.5) is in column 1, row 1.
  const auto box = target_box(0.2f, 0.4f, 0.2f, 0.2f);
  EXPECT_EQ(target_cell(box, 3, 4), 5);
  EXPECT_EQ(target_cell(box, 3, 4, -1, 0), 4);
  EXPECT_EQ(target_cell(box, 3, 4, 0, 1), 9);
  const auto corner = target_box(0.0f, 0.0f, 0.1f, 0.1f);
  EXPECT_EQ(target_cell(corner, 3, 4, -1, -1), 0);
  const auto far = target_box(0.95f, 0.95f, 0.1f, 0.1f);  // centre beyond the image: the last cell
  EXPECT_EQ(target_cell(far, 3, 4, 1, 1), 11);
  // x_rel from a malformed message: huge values clamp to the border, never overflow.
  EXPECT_EQ(target_cell(target_box(3e38f, -3e38f, 3e38f, 0), 3, 4), 3);
  const int from_nan = target_cell(target_box(std::numeric_limits<float>::quiet_NaN(), 0, 0, 0), 3, 4);
  EXPECT_TRUE(from_nan >= 0 && from_nan < 4) << from_nan;  // some cell of the first row, no UB
}

TEST(Neighbourhood, FeaturesAreTheMeanThenTheCellsAroundTheTarget) {
  Eigen::MatrixXf scene(2, 12);
  for (int p = 0; p < 12; ++p) scene.col(p) << static_cast<float>(p), static_cast<float>(10 * p);
  const Eigen::VectorXf f = neighbourhood_features(scene, 3, 4, target_box(0.2f, 0.4f, 0.2f, 0.2f));
  ASSERT_EQ(f.size(), kNeighbourhoodCells * 2);
  EXPECT_FLOAT_EQ(f(0), 5.5f);
  EXPECT_FLOAT_EQ(f(1), 55.0f);
  const std::vector<float> cells = {5, 4, 6, 1, 9};  // centre, left, right, above, below
  for (std::size_t k = 0; k < cells.size(); ++k) {
    EXPECT_FLOAT_EQ(f(2 + 2 * static_cast<int>(k)), cells[k]) << k;
    EXPECT_FLOAT_EQ(f(3 + 2 * static_cast<int>(k)), 10 * cells[k]) << k;
  }
  EXPECT_THROW(neighbourhood_features(scene, 3, 3, target_box(0, 0, 1, 1)), std::invalid_argument);
  RelationFeatures nan{};
  nan[7] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(neighbourhood_features(scene, 3, 4, nan), std::invalid_argument);
}

}  // namespace
}  // namespace aben::model
