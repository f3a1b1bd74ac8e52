#pragma once
// Gradient check for tests (double precision): compares an analytic gradient with central
// differences (f(x + h) - f(x - h)) / 2h entry by entry and reports the relative error
// ||analytic - numeric|| / ||analytic + numeric|| over the checked entries (pass: <= 1e-5).
// Large tensors are checked on a random subset of entries. Entries at a kink (ReLU near 0, max)
// are skipped: there the one-sided slopes (f(x+h)-f(x))/h and (f(x)-f(x-h))/h disagree.
//
// Typical use: run forward + backward once with a random projection loss L = sum(R .* y) (so
// dy = R), then check each parameter's grad() and the input gradient:
//   auto r = check_gradient([&] { return loss(); }, layer.weight().value(), layer.weight().grad());
//   EXPECT_TRUE(r.ok()) << r.describe();
#include <cstdint>
#include <functional>
#include <string>

#include "aben/nn/tensor.hpp"

namespace aben::nn {

struct GradCheckOptions {
  double step = 1e-6;            // h
  Index max_entries = 200;       // check all entries up to this many, else a random subset of it
  std::uint64_t seed = 7;        // chooses the subset
  double kink_tolerance = 1e-3;  // skip when |slope+ - slope-| > tol * max(1, |slope+|, |slope-|)
};

struct GradCheckResult {
  double relative_error = 0.0;  // over checked entries; 0 when both gradients are 0
  double max_abs_error = 0.0;
  double abs_error = 0.0;  // ||analytic - numeric|| over checked entries
  Index worst_index = -1;  // linear (column-major) index with the largest absolute error
  Index checked = 0;
  Index skipped = 0;  // kinks
  // Passes on the relative error, or when the two gradients differ by no more than `floor` in
  // absolute terms (a gradient that is exactly zero, e.g. a bias in front of a BatchNorm, has
  // a numeric estimate of pure rounding noise and no meaningful relative error).
  bool ok(double tolerance = 1e-5, double floor = 1e-10) const {
    return checked > 0 && (relative_error <= tolerance || abs_error <= floor);
  }
  std::string describe() const;
};

// `values` is perturbed in place (and restored); `loss` must recompute the scalar loss from it.
GradCheckResult check_gradient(const std::function<double()>& loss, double* values, const double* analytic,
                               Index n, const GradCheckOptions& options = {});

inline GradCheckResult check_gradient(const std::function<double()>& loss, MatMap<double> values,
                                      const Mat<double>& analytic, const GradCheckOptions& options = {}) {
  require_shape(analytic, values.rows(), values.cols(), "check_gradient analytic gradient");
  return check_gradient(loss, values.data(), analytic.data(), values.size(), options);
}
inline GradCheckResult check_gradient(const std::function<double()>& loss, Mat<double>& values,
                                      const Mat<double>& analytic, const GradCheckOptions& options = {}) {
  return check_gradient(loss, MatMap<double>(values.data(), values.rows(), values.cols()), analytic, options);
}

}  // namespace aben::nn
