// Performance profiles as rliable draws them: per artefact (paper table), every method shown is
// drawn over the same task × setting strata, and the bootstrap resamples runs within each stratum.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "report/results_table.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

struct ProfileSeries {
  std::string label;  // BC, Perturbed, DSP, DSP offline
  int runs = 0;       // runs per stratum (seeds common to the strata)
  std::vector<ProfilePoint> points;
};

struct ArtefactProfile {
  std::string artefact;
  std::vector<std::string> strata;  // task/noise/clean,perturbed, the same for every series
  std::vector<ProfileSeries> series;
  std::string gap;  // why nothing is drawn (no runs, or no stratum every method has); empty when drawn
};

// One entry per table of `tables` (the paper's: ReportLayout::paper_tables); `taus` are the
// thresholds of the profile.
std::vector<ArtefactProfile> artefact_profiles(const std::vector<TableSpec>& tables, const std::vector<ResultRecord>& results,
                                               const std::vector<double>& taus, uint64_t seed, int reps = 2000);

}  // namespace dspbench::report
