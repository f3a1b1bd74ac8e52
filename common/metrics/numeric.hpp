#pragma once
// numpy's float64 summation (pairwise, 8 accumulators, blocks of 128), so that means over
// items agree with pycocoevalcap's np.mean to the last bit.
#include <cstddef>
#include <span>

namespace aben::metrics {

inline double numpy_pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (std::size_t k = 0; k < 8; ++k) r[k] = a[k];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (std::size_t k = 0; k < 8; ++k) r[k] += a[i + k];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_pairwise_sum(a, n2) + numpy_pairwise_sum(a + n2, n - n2);
}

// np.mean of a 1-D float64 array.
inline double numpy_mean(std::span<const double> v) {
  if (v.empty()) return 0.0;
  return numpy_pairwise_sum(v.data(), v.size()) / static_cast<double>(v.size());
}

}  // namespace aben::metrics
