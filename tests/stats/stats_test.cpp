// mean, sample std and Welch's t-test against values computed independently with mpmath 1.2
// (the regularised incomplete beta: p = I_{df/(df+t^2)}(df/2, 1/2), 30 digits).
#include "aben/stats/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace aben::stats {
namespace {

TEST(Stats, MeanAndSampleStd) {
  const std::vector<double> a{0.61, 0.58, 0.63, 0.60, 0.59};
  EXPECT_NEAR(mean(a), 0.602, 1e-15);
  EXPECT_NEAR(sample_std(a), 0.019235384061671362, 1e-15);  // n - 1 in the denominator
  const std::vector<double> hand{2, 4, 4, 4, 5, 5, 7, 9};   // sum of squares 32, n - 1 = 7
  EXPECT_DOUBLE_EQ(mean(hand), 5.0);
  EXPECT_NEAR(sample_std(hand), std::sqrt(32.0 / 7.0), 1e-15);
}

TEST(Stats, WelchMatchesMpmath) {
  struct Case {
    std::vector<double> a, b;
    double t, df, p;
  };
  const std::vector<Case> cases{
      // Equal variances: df is n_a + n_b - 2 = 8, as for Student's test.
      {{0.61, 0.58, 0.63, 0.60, 0.59},
       {0.55, 0.57, 0.52, 0.56, 0.54},
       4.4387726572446432,
       8.0,
       0.0021714904172477163},
      // Unequal sizes and variances.
      {{1, 2, 3, 4}, {2, 4, 6, 8, 10, 12}, -2.7136021011998726, 6.5946709729511506, 0.031824443780841513},
      // Nearly equal means: p close to 1.
      {{0.2245, 0.2301, 0.2199, 0.2287, 0.2262},
       {0.2251, 0.2240, 0.2310, 0.2205, 0.2290},
       -0.01553729079254706,
       7.9862510492449255,
       0.98798467523839896},
  };
  for (const auto& c : cases) {
    const WelchTest w = welch_t_test(c.a, c.b);
    EXPECT_NEAR(w.t, c.t, 1e-12 * std::fabs(c.t) + 1e-14);
    EXPECT_NEAR(w.df, c.df, 1e-12 * c.df);
    EXPECT_NEAR(w.p, c.p, 1e-10 * c.p);
    // Two-sided: swapping the samples flips t and keeps p.
    const WelchTest s = welch_t_test(c.b, c.a);
    EXPECT_NEAR(s.t, -w.t, 1e-14);
    EXPECT_NEAR(s.p, w.p, 1e-14);
  }
}

TEST(Stats, WelchDegenerateAndErrors) {
  const std::vector<double> same{0.5, 0.5, 0.5}, other{0.7, 0.7};
  EXPECT_EQ(welch_t_test(same, same).p, 1.0);
  EXPECT_EQ(welch_t_test(same, same).t, 0.0);
  EXPECT_EQ(welch_t_test(same, other).p, 0.0);
  EXPECT_TRUE(std::isinf(welch_t_test(same, other).t));
  EXPECT_LT(welch_t_test(same, other).t, 0);
  EXPECT_EQ(welch_t_test(same, other).df, 3.0);
  const std::vector<double> one{0.5}, empty;
  EXPECT_THROW(welch_t_test(one, same), std::invalid_argument);
  EXPECT_THROW(sample_std(one), std::invalid_argument);
  EXPECT_THROW(mean(empty), std::invalid_argument);
  const std::vector<double> nan{0.5, std::nan("")};
  EXPECT_THROW(mean(nan), std::invalid_argument);
}

}  // namespace
}  // namespace aben::stats
