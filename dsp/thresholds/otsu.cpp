// Otsu's method on log δ (paper appendix: 40-bin histogram in log space).
#include <algorithm>
#include <array>
#include <cmath>

#include "dsp/thresholds/detail.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {

double otsu_threshold(std::span<const double> errors) {
  constexpr int kBins = 40;
  const std::vector<double> logs = detail::log_errors("otsu", errors);
  if (detail::all_equal(errors)) return errors.front();
  const auto [min_it, max_it] = std::minmax_element(logs.begin(), logs.end());
  const double lo = *min_it;
  const double width = (*max_it - lo) / kBins;

  std::array<double, kBins> counts{};
  std::array<double, kBins> sums{};
  for (double x : logs) {
    // NumPy's histogram closes the last bin, so the maximum lands in bin 39.
    const int bin = std::min(kBins - 1, static_cast<int>(std::floor((x - lo) / width)));
    counts[bin] += 1.0;
    sums[bin] += x;
  }

  const double total_count = static_cast<double>(logs.size());
  double total_sum = 0.0;
  for (double s : sums) total_sum += s;

  // The minimum sits in bin 0 and the maximum in bin 39, so every inner edge splits the data
  // into two non-empty classes.
  int best_edge = 1;
  double best_score = -1.0;
  double below_count = 0.0;
  double below_sum = 0.0;
  for (int edge = 1; edge < kBins; ++edge) {
    below_count += counts[edge - 1];
    below_sum += sums[edge - 1];
    const double above_count = total_count - below_count;
    const double gap = below_sum / below_count - (total_sum - below_sum) / above_count;
    // n₀·n₁·(m₀ − m₁)² is the between-class variance up to the constant factor 1/n².
    const double score = below_count * above_count * gap * gap;
    if (score > best_score) {
      best_score = score;
      best_edge = edge;
    }
  }
  return std::exp(lo + best_edge * width);
}

}  // namespace dspbench::thresholds
