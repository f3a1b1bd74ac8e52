#include "aben/nn/gradcheck.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

#include "aben/nn/rng.hpp"

namespace aben::nn {

std::string GradCheckResult::describe() const {
  std::ostringstream s;
  s << "relative error " << relative_error << " (absolute " << abs_error << ") over " << checked
    << " entries (" << skipped << " kinks skipped), max abs error " << max_abs_error << " at index "
    << worst_index;
  return s.str();
}

GradCheckResult check_gradient(const std::function<double()>& loss, double* values, const double* analytic,
                               Index n, const GradCheckOptions& options) {
  std::vector<Index> idx(static_cast<std::size_t>(n));
  std::iota(idx.begin(), idx.end(), Index{0});
  if (n > options.max_entries) {
    Rng rng(options.seed);
    for (Index i = 0; i < options.max_entries; ++i) {  // partial Fisher-Yates
      const Index j = i + static_cast<Index>(rng.below(static_cast<std::uint64_t>(n - i)));
      std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
    }
    idx.resize(static_cast<std::size_t>(options.max_entries));
  }
  GradCheckResult r;
  double diff2 = 0.0, sum2 = 0.0;
  const double h = options.step;
  for (Index i : idx) {
    const double saved = values[i];
    values[i] = saved + h;
    const double fp = loss();
    values[i] = saved - h;
    const double fm = loss();
    values[i] = saved;
    const double f0 = loss();
    const double slope_p = (fp - f0) / h, slope_m = (f0 - fm) / h;
    const double scale = std::max({1.0, std::abs(slope_p), std::abs(slope_m)});
    if (std::abs(slope_p - slope_m) > options.kink_tolerance * scale) {
      ++r.skipped;
      continue;
    }
    const double numeric = (fp - fm) / (2 * h);
    const double a = analytic[i];
    diff2 += (a - numeric) * (a - numeric);
    sum2 += (a + numeric) * (a + numeric);
    const double err = std::abs(a - numeric);
    if (err > r.max_abs_error || r.worst_index < 0) {
      r.max_abs_error = err;
      r.worst_index = i;
    }
    ++r.checked;
  }
  r.abs_error = std::sqrt(diff2);
  r.relative_error = sum2 > 0 ? std::sqrt(diff2) / std::sqrt(sum2) : (diff2 > 0 ? 1.0 : 0.0);
  return r;
}

}  // namespace aben::nn
