#include "aben/model/relation_features.hpp"

#include <gtest/gtest.h>

namespace aben::model {
namespace {

TEST(RelationFeatures, MatchesEquation2OnHandComputedBoxes) {
  const Box target{150, 120, 40, 60};  // x, y, w, h
  const Box source{100, 100, 200, 300};
  const auto r = relation_features(target, source, 640, 480);
  const float expected[15] = {
      // target / source: (x_t - x_s)/W_s, (y_t - y_s)/H_s, w_t/W_s, h_t/H_s, w_t h_t/(W_s H_s)
      50.0f / 200, 20.0f / 300, 40.0f / 200, 60.0f / 300, 2400.0f / 60000,
      // target / image
      150.0f / 640, 120.0f / 480, 40.0f / 640, 60.0f / 480, 2400.0f / 307200,
      // source / image
      100.0f / 640, 100.0f / 480, 200.0f / 640, 300.0f / 480, 60000.0f / 307200};
  for (int i = 0; i < kRelationDim; ++i)
    EXPECT_FLOAT_EQ(r[static_cast<std::size_t>(i)], expected[i]) << "dim " << i;
}

TEST(RelationFeatures, RejectsDegenerateSource) {
  EXPECT_THROW(relation_features(Box{0, 0, 1, 1}, Box{0, 0, 0, 5}, 640, 480), std::invalid_argument);
  EXPECT_THROW(relation_features(Box{0, 0, 1, 1}, Box{0, 0, 5, 5}, 0, 480), std::invalid_argument);
}

TEST(RelationFeatures, StatisticsAndStandardisation) {
  std::vector<RelationFeatures> f(4);
  for (int k = 0; k < 4; ++k)
    for (int d = 0; d < kRelationDim; ++d)
      f[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)] = d == 3 ? 7.0f : static_cast<float>(k + d);
  const auto st = compute_relation_stats(f);
  EXPECT_FLOAT_EQ(st.mean[0], 1.5f);
  EXPECT_FLOAT_EQ(st.std[0], std::sqrt(1.25f));  // population std of 0, 1, 2, 3
  EXPECT_FLOAT_EQ(st.std[3], 1.0f);              // constant dimension: std stored as 1
  const auto z = standardise(f[0], st);
  EXPECT_FLOAT_EQ(z[0], -1.5f / std::sqrt(1.25f));
  EXPECT_FLOAT_EQ(z[3], 0.0f);
  // standardised training features have mean 0 and std 1
  std::vector<RelationFeatures> zs;
  for (const auto& x : f) zs.push_back(standardise(x, st));
  const auto zst = compute_relation_stats(zs);
  EXPECT_NEAR(zst.mean[5], 0.0f, 1e-6);
  EXPECT_NEAR(zst.std[5], 1.0f, 1e-6);
  EXPECT_THROW(compute_relation_stats({}), std::invalid_argument);
}

}  // namespace
}  // namespace aben::model
