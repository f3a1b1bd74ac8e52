#pragma once
// Summary statistics of a few repeated runs: the mean, the sample standard deviation (n - 1) and
// Welch's two-sided t-test of two means with unequal variances. The t distribution is Boost.Math's
// students_t; nothing here approximates a CDF by hand.
#include <span>

namespace aben::stats {

// Throws std::invalid_argument on an empty sample or a non-finite value.
double mean(std::span<const double> x);
// sqrt(sum (x - mean)^2 / (n - 1)); throws std::invalid_argument when n < 2.
double sample_std(std::span<const double> x);

struct WelchTest {
  double t = 0;   // (mean(a) - mean(b)) / sqrt(s_a^2 / n_a + s_b^2 / n_b)
  double df = 0;  // Welch-Satterthwaite degrees of freedom
  double p = 1;   // two-sided: P(|T_df| >= |t|)
};
// Welch's two-sided t-test of mean(a) == mean(b). Throws std::invalid_argument when a sample has
// fewer than 2 values. When both samples have zero variance the test is degenerate: equal means
// give t = 0, p = 1; different means give t = +-infinity, p = 0; df is then n_a + n_b - 2.
WelchTest welch_t_test(std::span<const double> a, std::span<const double> b);

}  // namespace aben::stats
