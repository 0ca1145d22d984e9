// When success along training has stopped moving: its last kFlatWindow checkpoints lie within
// `tolerance` of one another. The sweep's early stop (profile key curve_stop_flat) and the page's
// convergence banner apply this one rule, each with its own minimum length and tolerance.
#pragma once

#include <algorithm>
#include <vector>

namespace dspbench {

constexpr int kFlatWindow = 3;

// False for fewer than kFlatWindow values.
inline bool last_values_within(const std::vector<double>& values, double tolerance) {
  if (values.size() < static_cast<size_t>(kFlatWindow)) return false;
  const auto tail = values.end() - kFlatWindow;
  const auto [low, high] = std::minmax_element(tail, values.end());
  return *high - *low <= tolerance + 1e-12;
}

}  // namespace dspbench
