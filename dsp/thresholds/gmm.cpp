// Two-component Gaussian mixture on log δ (paper appendix: scikit-learn GaussianMixture,
// means initialised at the 10th/90th percentiles, up to 500 iterations, reg_covar 1e-6).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dsp/thresholds/detail.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {
namespace {

constexpr int kMaxIterations = 500;
constexpr double kTolerance = 1e-3;      // on the mean log-likelihood, as scikit-learn
constexpr double kRegularisation = 1e-6; // added to each variance, as reg_covar

struct Component {
  double weight;
  double mean;
  double variance;
};

double log_weighted_density(const Component& c, double x) {
  const double d = x - c.mean;
  return std::log(c.weight) - 0.5 * std::log(2.0 * std::numbers::pi * c.variance) -
         d * d / (2.0 * c.variance);
}

// The x in [a.mean, b.mean] (a.mean < b.mean) where both weighted densities are equal.
// Taking logs turns the equation into a quadratic a·x² + b·x + c = 0.
double equal_posterior_point(const Component& a, const Component& b) {
  const double qa = 1.0 / (2.0 * b.variance) - 1.0 / (2.0 * a.variance);
  const double qb = a.mean / a.variance - b.mean / b.variance;
  const double qc = b.mean * b.mean / (2.0 * b.variance) - a.mean * a.mean / (2.0 * a.variance) +
                    std::log(a.weight / b.weight) - 0.5 * std::log(a.variance / b.variance);
  const double midpoint = 0.5 * (a.mean + b.mean);
  auto inside = [&](double x) { return std::isfinite(x) && x >= a.mean && x <= b.mean; };

  std::vector<double> roots;
  if (std::abs(qa) <= 1e-12 * std::max(std::abs(qb), 1.0)) {
    // Equal variances: the log-ratio is linear in x.
    if (qb != 0.0) roots.push_back(-qc / qb);
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      // The cancellation-free form of the two roots.
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      roots.push_back(q / qa);
      if (q != 0.0) roots.push_back(qc / q);
    }
  }
  double best = midpoint;
  bool found = false;
  for (double r : roots) {
    if (inside(r) && (!found || std::abs(r - midpoint) < std::abs(best - midpoint))) {
      best = r;
      found = true;
    }
  }
  return best;  // midpoint when one component dominates the whole interval
}

}  // namespace

double gmm_threshold(std::span<const double> errors) {
  std::vector<double> logs = detail::log_errors("gmm", errors);
  if (detail::all_equal(errors)) return errors.front();
  const std::size_t n = logs.size();

  std::vector<double> sorted = logs;
  std::sort(sorted.begin(), sorted.end());
  double mean_low = detail::percentile_sorted(sorted, 0.10);
  double mean_high = detail::percentile_sorted(sorted, 0.90);
  if (mean_low == mean_high) {
    // Most of the batch is one value; the extremes still separate the components.
    mean_low = sorted.front();
    mean_high = sorted.back();
  }
  double grand_mean = 0.0;
  for (double x : logs) grand_mean += x;
  grand_mean /= static_cast<double>(n);
  double pooled = 0.0;
  for (double x : logs) pooled += (x - grand_mean) * (x - grand_mean);
  pooled = pooled / static_cast<double>(n) + kRegularisation;

  Component comp[2] = {{0.5, mean_low, pooled}, {0.5, mean_high, pooled}};
  std::vector<double> resp_high(n);
  double previous_bound = -std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    // E-step in log space so far-out points do not underflow both densities to zero.
    double bound = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double l0 = log_weighted_density(comp[0], logs[i]);
      const double l1 = log_weighted_density(comp[1], logs[i]);
      const double top = std::max(l0, l1);
      const double log_norm = top + std::log(std::exp(l0 - top) + std::exp(l1 - top));
      resp_high[i] = std::exp(l1 - log_norm);
      bound += log_norm;
    }
    bound /= static_cast<double>(n);

    // M-step. The 10·ε floor on the responsibilities mirrors scikit-learn and keeps an empty
    // component from dividing by zero.
    double count[2] = {10 * std::numeric_limits<double>::epsilon(),
                       10 * std::numeric_limits<double>::epsilon()};
    double sum[2] = {0.0, 0.0};
    for (std::size_t i = 0; i < n; ++i) {
      count[0] += 1.0 - resp_high[i];
      count[1] += resp_high[i];
      sum[0] += (1.0 - resp_high[i]) * logs[i];
      sum[1] += resp_high[i] * logs[i];
    }
    for (int k = 0; k < 2; ++k) comp[k].mean = sum[k] / count[k];
    double squares[2] = {0.0, 0.0};
    for (std::size_t i = 0; i < n; ++i) {
      const double d0 = logs[i] - comp[0].mean;
      const double d1 = logs[i] - comp[1].mean;
      squares[0] += (1.0 - resp_high[i]) * d0 * d0;
      squares[1] += resp_high[i] * d1 * d1;
    }
    for (int k = 0; k < 2; ++k) {
      comp[k].variance = squares[k] / count[k] + kRegularisation;
      comp[k].weight = count[k] / static_cast<double>(n);
    }
    if (std::abs(bound - previous_bound) < kTolerance) break;
    previous_bound = bound;
  }

  if (comp[0].mean > comp[1].mean) std::swap(comp[0], comp[1]);
  if (comp[0].mean == comp[1].mean) return std::exp(comp[0].mean);
  return std::exp(equal_posterior_point(comp[0], comp[1]));
}

}  // namespace dspbench::thresholds
