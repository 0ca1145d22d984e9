// The paper's fixed thresholds, built from the batch mean and sample standard deviation.
#include <cmath>

#include "dsp/thresholds/detail.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {
namespace {

struct Moments {
  double mean = 0.0;
  double variance = 0.0;  // with M − 1, as in the paper; 0 for a single value
  double stddev = 0.0;
};

Moments moments(std::string_view method, std::span<const double> errors) {
  detail::demand_usable(method, errors);
  Moments m;
  // An all-equal batch must give back exactly that value so that δ ≤ γ keeps every sample;
  // a rounded sum/M could land an ulp below it.
  if (detail::all_equal(errors)) {
    m.mean = errors.front();
    return m;
  }
  for (double e : errors) m.mean += e;
  m.mean /= static_cast<double>(errors.size());
  if (errors.size() < 2) return m;
  double squares = 0.0;
  for (double e : errors) squares += (e - m.mean) * (e - m.mean);
  m.variance = squares / static_cast<double>(errors.size() - 1);
  m.stddev = std::sqrt(m.variance);
  return m;
}

}  // namespace

double mean_threshold(std::span<const double> errors) { return moments("mean", errors).mean; }

double strict_threshold(std::span<const double> errors) {
  const Moments m = moments("strict", errors);
  return m.mean - m.stddev;
}

double strict_variance_threshold(std::span<const double> errors) {
  const Moments m = moments("strict_var", errors);
  return m.mean - m.variance;
}

double loose_threshold(std::span<const double> errors) {
  const Moments m = moments("loose", errors);
  return m.mean + m.stddev;
}

}  // namespace dspbench::thresholds
