#include "report/profiles.hpp"

#include <algorithm>
#include <map>

#include "core/rng.hpp"
#include "report/claims.hpp"

namespace dspbench::report {

namespace {
std::string series_of(const TableCell& c) {
  if (c.method == "bc") return "BC";
  if (c.method == "dp") return "Perturbed";
  return c.mode == "offline" ? "DSP offline" : "DSP";
}
}  // namespace

std::vector<ArtefactProfile> artefact_profiles(const std::vector<TableSpec>& tables, const std::vector<ResultRecord>& results,
                                               const std::vector<double>& taus, uint64_t seed, int reps) {
  std::vector<ArtefactProfile> out;
  const Rng root(seed);
  for (const auto& spec : tables) {
    ArtefactProfile a;
    a.artefact = spec.name;
    std::vector<std::string> order;           // series in table order
    std::map<std::string, StrataScores> runs;  // series → stratum → seed → score
    for (const auto& cell : spec.cells) {
      const std::string s = series_of(cell);
      if (std::find(order.begin(), order.end(), s) == order.end()) order.push_back(s);
      // An aggregate's tasks are strata of their own (demo_counts has only aggregates); where a
      // table also has the task's own cell, both name the same stratum and the same runs.
      const std::vector<std::string> tasks = cell.tasks.empty() ? std::vector<std::string>{cell.task} : cell.tasks;
      for (const auto& task : tasks) {
        const std::string stratum = task + "/" + cell.noise + "/" + std::to_string(cell.clean) + "," + std::to_string(cell.perturbed);
        for (const auto& r : results)
          if (cell_matches(cell, r, task)) runs[s][stratum][r.seed] = r.success_rate;
      }
    }
    std::vector<std::string> shown;
    for (const auto& s : order)
      if (runs.count(s)) shown.push_back(s);
    if (shown.empty()) {
      a.gap = "no runs of this table's cells";
      out.push_back(a);
      continue;
    }
    // Strata every shown method has: a profile pooled over different configurations per method
    // would compare unlike things.
    for (const auto& [stratum, v] : runs.at(shown.front())) {
      bool all = true;
      for (const auto& s : shown) all = all && runs.at(s).count(stratum);
      if (all) a.strata.push_back(stratum);
    }
    if (a.strata.empty()) {
      a.gap = "no task × setting stratum has runs of every method shown (" + std::to_string(shown.size()) + " methods)";
      out.push_back(a);
      continue;
    }
    for (const auto& s : shown) {
      const ScoreMatrix m = matrix_over(runs.at(s), a.strata);
      if (m.empty()) continue;  // its strata share no seed
      Rng rng = root.child("profile/" + spec.name + "/" + s);
      a.series.push_back({s, static_cast<int>(m.runs()), performance_profile(m, taus, rng, static_cast<size_t>(reps))});
    }
    if (a.series.empty()) a.gap = "the strata share no seed";
    out.push_back(a);
  }
  return out;
}

}  // namespace dspbench::report
