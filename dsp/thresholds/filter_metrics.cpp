#include "dsp/thresholds/filter_metrics.hpp"

#include "core/error.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {
namespace {

std::optional<double> ratio(std::size_t numerator, std::size_t denominator) {
  if (denominator == 0) return std::nullopt;
  return static_cast<double>(numerator) / static_cast<double>(denominator);
}

}  // namespace

void FilterCounts::add(bool dropped, bool perturbed) {
  if (perturbed)
    ++(dropped ? perturbed_dropped : perturbed_kept);
  else
    ++(dropped ? clean_dropped : clean_kept);
}

void FilterCounts::add_batch(const std::vector<bool>& dropped, const std::vector<bool>& perturbed) {
  DSP_DEMAND(dropped.size() == perturbed.size(),
             "filter metrics: " << dropped.size() << " dropped flags but " << perturbed.size()
                                << " perturbed labels; they must describe the same samples");
  for (std::size_t i = 0; i < dropped.size(); ++i) add(dropped[i], perturbed[i]);
}

FilterCounts& FilterCounts::operator+=(const FilterCounts& other) {
  perturbed_dropped += other.perturbed_dropped;
  perturbed_kept += other.perturbed_kept;
  clean_dropped += other.clean_dropped;
  clean_kept += other.clean_kept;
  return *this;
}

std::size_t FilterCounts::total() const {
  return perturbed_dropped + perturbed_kept + clean_dropped + clean_kept;
}

std::optional<double> FilterCounts::recall() const { return ratio(perturbed_dropped, perturbed()); }
std::optional<double> FilterCounts::precision() const { return ratio(perturbed_dropped, dropped()); }
std::optional<double> FilterCounts::accuracy() const {
  return ratio(perturbed_dropped + clean_kept, total());
}
std::optional<double> FilterCounts::kept_fraction() const {
  return ratio(perturbed_kept + clean_kept, total());
}

FilterCounts count_filter(std::span<const double> errors, double threshold,
                          const std::vector<bool>& perturbed) {
  DSP_DEMAND(errors.size() == perturbed.size(),
             "filter metrics: " << errors.size() << " errors but " << perturbed.size()
                                << " perturbed labels; they must describe the same samples");
  FilterCounts counts;
  for (std::size_t i = 0; i < errors.size(); ++i) counts.add(!keeps(errors[i], threshold), perturbed[i]);
  return counts;
}

}  // namespace dspbench::thresholds
