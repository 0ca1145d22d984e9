// Two-means clustering on log δ; the cut is the midpoint of the two centres.
#include <algorithm>
#include <cmath>

#include "dsp/thresholds/detail.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {

double kmeans_threshold(std::span<const double> errors) {
  constexpr int kMaxRounds = 300;
  const std::vector<double> logs = detail::log_errors("kmeans", errors);
  if (detail::all_equal(errors)) return errors.front();
  const auto [min_it, max_it] = std::minmax_element(logs.begin(), logs.end());
  // Extreme initial centres make the result deterministic (no k-means++ draws) and keep both
  // clusters non-empty: the minimum always stays with the low centre, the maximum with the high.
  double low = *min_it;
  double high = *max_it;
  std::vector<char> in_high(logs.size(), 0);
  for (int round = 0; round < kMaxRounds; ++round) {
    bool changed = false;
    double low_sum = 0.0, high_sum = 0.0;
    std::size_t low_count = 0, high_count = 0;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      const char assign = std::abs(logs[i] - high) < std::abs(logs[i] - low) ? 1 : 0;
      changed = changed || assign != in_high[i] || round == 0;
      in_high[i] = assign;
      if (assign) {
        high_sum += logs[i];
        ++high_count;
      } else {
        low_sum += logs[i];
        ++low_count;
      }
    }
    if (low_count > 0) low = low_sum / static_cast<double>(low_count);
    if (high_count > 0) high = high_sum / static_cast<double>(high_count);
    if (!changed) break;
  }
  return std::exp(0.5 * (low + high));
}

}  // namespace dspbench::thresholds
