#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.hpp"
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

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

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
