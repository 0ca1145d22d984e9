// How well a threshold separates perturbed from clean samples, when the ground truth is known
// (synthetic noise injection). "Positive" = perturbed, "detected" = dropped by the filter.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace dspbench::thresholds {

struct FilterCounts {
  std::size_t perturbed_dropped = 0;
  std::size_t perturbed_kept = 0;
  std::size_t clean_dropped = 0;
  std::size_t clean_kept = 0;

  void add(bool dropped, bool perturbed);
  // One batch; both vectors must have the same length.
  void add_batch(const std::vector<bool>& dropped, const std::vector<bool>& perturbed);
  FilterCounts& operator+=(const FilterCounts& other);

  std::size_t total() const;
  std::size_t perturbed() const { return perturbed_dropped + perturbed_kept; }
  std::size_t dropped() const { return perturbed_dropped + clean_dropped; }

  // Undefined ratios (zero denominator) are nullopt rather than a made-up 0 or 1, so a
  // report can print "n/a" instead of a misleading number.
  std::optional<double> recall() const;         // perturbed dropped / perturbed seen
  std::optional<double> precision() const;      // perturbed dropped / dropped
  std::optional<double> accuracy() const;       // (perturbed dropped + clean kept) / all
  std::optional<double> kept_fraction() const;  // kept / all
};

// Applies the keep rule δ ≤ γ to one batch and tallies it against the labels.
FilterCounts count_filter(std::span<const double> errors, double threshold,
                          const std::vector<bool>& perturbed);

}  // namespace dspbench::thresholds
