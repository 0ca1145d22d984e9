#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.hpp"
#include "core/provenance.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {

const std::vector<ThresholdEntry>& threshold_registry() {
  // A new threshold: implement it in its own file, declare it in thresholds.hpp, add one line.
  static const std::vector<ThresholdEntry> registry = {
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
  };
  return registry;
}

std::vector<std::string> threshold_names() {
  std::vector<std::string> names;
  for (const ThresholdEntry& e : threshold_registry()) names.emplace_back(e.name);
  return names;
}

const ThresholdEntry& find_threshold(std::string_view name) {
  const std::vector<ThresholdEntry>& registry = threshold_registry();
  for (const ThresholdEntry& e : registry)
    if (e.name == name) return e;
  const ThresholdEntry* nearest = &registry.front();
  for (const ThresholdEntry& e : registry)
    if (edit_distance(name, e.name) < edit_distance(name, nearest->name)) nearest = &e;
  std::ostringstream known;
  for (std::size_t i = 0; i < registry.size(); ++i) known << (i ? ", " : "") << registry[i].name;
  DSP_DEMAND(false, "unknown threshold '" << name << "'; did you mean '" << nearest->name
                                          << "'? Known thresholds: " << known.str());
  return registry.front();  // unreachable
}

double compute_threshold(std::string_view name, std::span<const double> errors) {
  const ThresholdEntry& entry = find_threshold(name);
  if (entry.log_space) demand_log_space_ready(entry.name, errors);
  return entry.compute(errors);
}

}  // namespace dspbench::thresholds
