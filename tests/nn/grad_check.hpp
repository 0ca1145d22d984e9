// Central finite-difference checks for hand-written gradients (shared by the nn and dsp tests).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>

namespace dspbench::testing {

struct GradCheckResult {
  int checked = 0;
  int failures = 0;
  double worst_excess = 0.0;  // largest |num − ana| − tolerance
  std::string first_failure;
};

inline double central_difference(float* values, long i, const std::function<double()>& loss, double h) {
  const float saved = values[i];
  values[i] = static_cast<float>(saved + h);
  const double plus = loss();
  values[i] = static_cast<float>(saved - h);
  const double minus = loss();
  values[i] = saved;
  // Use the step actually representable in float, not the nominal h.
  const double step = static_cast<double>(static_cast<float>(saved + h)) - static_cast<float>(saved - h);
  return (plus - minus) / step;
}

// For each index i in [0, n): numeric = (L(v_i + h) − L(v_i − h)) / 2h, compared with
// analytic[i] as |num − ana| ≤ atol + rtol · max(|num|, |ana|). `values` is restored.
// With retry_h > 0 a mismatch is re-tested with that smaller step: a ReLU-type kink inside
// [v − h, v + h] spoils one step but rarely both, while a wrong gradient fails at any step.
inline GradCheckResult check_gradient(float* values, const float* analytic, long n,
                                      const std::function<double()>& loss, double h, double atol,
                                      double rtol, double retry_h = 0.0) {
  GradCheckResult r;
  for (long i = 0; i < n; ++i) {
    const double ana = analytic[i];
    auto excess_at = [&](double step, double* num_out) {
      const double num = central_difference(values, i, loss, step);
      *num_out = num;
      return std::abs(num - ana) - (atol + rtol * std::max(std::abs(num), std::abs(ana)));
    };
    double num = 0.0;
    double excess = excess_at(h, &num);
    if (excess > 0.0 && retry_h > 0.0) {
      double num2 = 0.0;
      const double excess2 = excess_at(retry_h, &num2);
      if (excess2 < excess) {
        excess = excess2;
        num = num2;
      }
    }
    ++r.checked;
    if (excess > 0.0) {
      if (r.failures == 0) {
        std::ostringstream oss;
        oss << "index " << i << ": numeric " << num << " vs analytic " << ana;
        r.first_failure = oss.str();
      }
      ++r.failures;
    }
    r.worst_excess = std::max(r.worst_excess, excess);
  }
  return r;
}

}  // namespace dspbench::testing
