// Helpers shared by the threshold implementations; not part of the public API.
#pragma once

#include <span>
#include <string_view>
#include <vector>

namespace dspbench::thresholds::detail {

// Demands a non-empty, all-finite batch (method names the caller in the message).
void demand_usable(std::string_view method, std::span<const double> errors);
// True for a batch with a single distinct value (callers return that value unchanged).
bool all_equal(std::span<const double> values);
// Validates (> 0, finite) and returns log δ.
std::vector<double> log_errors(std::string_view method, std::span<const double> errors);
// NumPy's default (linear) percentile, q in [0, 1]; `sorted` must be ascending.
double percentile_sorted(const std::vector<double>& sorted, double q);

}  // namespace dspbench::thresholds::detail
