#include "dsp/thresholds/detail.hpp"

#include <cmath>

#include "core/error.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {

void demand_log_space_ready(std::string_view method, std::span<const double> errors) {
  for (std::size_t i = 0; i < errors.size(); ++i) {
    DSP_DEMAND(std::isfinite(errors[i]) && errors[i] > 0.0,
               "threshold '" << method << "' works on log(error) and needs every error > 0 and "
                             << "finite, but error #" << i << " is " << errors[i]);
  }
}

namespace detail {

void demand_usable(std::string_view method, std::span<const double> errors) {
  DSP_DEMAND(!errors.empty(), "threshold '" << method << "' needs at least one error value");
  for (std::size_t i = 0; i < errors.size(); ++i) {
    DSP_DEMAND(std::isfinite(errors[i]),
               "threshold '" << method << "': error #" << i << " is not finite (" << errors[i] << ")");
  }
}

bool all_equal(std::span<const double> values) {
  for (double v : values)
    if (v != values.front()) return false;
  return true;
}

std::vector<double> log_errors(std::string_view method, std::span<const double> errors) {
  demand_usable(method, errors);
  demand_log_space_ready(method, errors);
  std::vector<double> logs(errors.size());
  for (std::size_t i = 0; i < errors.size(); ++i) logs[i] = std::log(errors[i]);
  return logs;
}

double percentile_sorted(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  if (below + 1 >= sorted.size()) return sorted.back();
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[below + 1] - sorted[below]);
}

}  // namespace detail
}  // namespace dspbench::thresholds
