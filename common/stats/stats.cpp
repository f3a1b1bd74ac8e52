#include "aben/stats/stats.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace aben::stats {

double mean(std::span<const double> x) {
  if (x.empty()) throw std::invalid_argument("stats::mean: empty sample");
  double sum = 0;
  for (double v : x) {
    if (!std::isfinite(v)) throw std::invalid_argument("stats: non-finite value " + std::to_string(v));
    sum += v;
  }
  return sum / static_cast<double>(x.size());
}

double sample_std(std::span<const double> x) {
  if (x.size() < 2)
    throw std::invalid_argument("stats::sample_std: needs 2 values or more, got " + std::to_string(x.size()));
  const double m = mean(x);
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

WelchTest welch_t_test(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2)
    throw std::invalid_argument("stats::welch_t_test: each sample needs 2 values or more, got " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()));
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double sa = sample_std(a), sb = sample_std(b);
  const double va = sa * sa / na, vb = sb * sb / nb;  // squared standard errors
  const double diff = mean(a) - mean(b);
  WelchTest r;
  if (va + vb == 0) {
    r.df = na + nb - 2;
    r.t = diff == 0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), diff);
    r.p = diff == 0 ? 1.0 : 0.0;
    return r;
  }
  r.t = diff / std::sqrt(va + vb);
  r.df = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  const boost::math::students_t dist(r.df);
  r.p = 2 * boost::math::cdf(boost::math::complement(dist, std::fabs(r.t)));
  return r;
}

}  // namespace aben::stats
