#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {

Registry<ThresholdEntry>& threshold_registry() {
  // A new threshold: implement it in its own file, declare it in thresholds.hpp, add one line.
  static Registry<ThresholdEntry> registry("threshold", {
      {"mean", "batch mean of the errors, mu (paper default, action-level noise)",
       &mean_threshold, false},
      {"strict", "mu - sigma (paper, trajectory-level noise); drops more samples",
       &strict_threshold, false},
      {"strict_var", "mu - sigma^2, the other reading of the paper's strict threshold (sigma^2 = sample variance)",
       &strict_variance_threshold, false},
      {"loose", "mu + sigma; keeps more samples", &loose_threshold, false},
      {"otsu", "Otsu's method on log(error), 40-bin histogram", &otsu_threshold, true},
      {"gmm", "two-component Gaussian mixture on log(error), equal-posterior point",
       &gmm_threshold, true},
      {"kmeans", "two-means on log(error), midpoint of the centres", &kmeans_threshold, true},
  });
  return registry;
}

std::vector<std::string> threshold_names() { return threshold_registry().names(); }

const ThresholdEntry& find_threshold(std::string_view name) { return threshold_registry().find(name); }

double compute_threshold(std::string_view name, std::span<const double> errors) {
  const ThresholdEntry& entry = find_threshold(name);
  if (entry.log_space) demand_log_space_ready(entry.name, errors);
  return entry.compute(errors);
}

}  // namespace dspbench::thresholds
