// What a grid declares for the page besides its tables: the figures ([[figure]]) and the claims
// ([[claim]]) with the cells each reads (benchmark/grid_figures.hpp and grid_claims.hpp parse
// them; grids/paper.toml's header documents the keys). Plain data: the report draws and checks
// exactly what is listed, and names no method, task, mix or threshold of its own.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace dspbench::report {

// A threshold chosen per noise: `by_noise` where the noise is listed, `fallback` elsewhere
// (the paper's rule is μ̂ with μ̂−σ̂ for the trajectory-level types).
struct ThresholdChoice {
  std::string fallback = "mean";
  std::map<std::string, std::string> by_noise{};
  const std::string& of(const std::string& noise) const {
    const auto it = by_noise.find(noise);
    return it == by_noise.end() ? fallback : it->second;
  }
};

// A noise of a figure: as result rows name it, as the legend names it ("Type 1"), the
// threshold its rows used (filter_recall), and whether it is trajectory-level.
struct FigureNoise {
  std::string noise, label, threshold;
  bool trajectory = false;
};

// A line of a demo_counts figure: its method's rows on clean data; `threshold` and `mode` are
// matched when not empty (a method with a filter).
struct FigureSeries {
  std::string method, label, threshold, mode;
};

// One [[figure]]. filter_recall and thresholds draw a figure per task; demo_counts one over
// the tasks (every task with rows when `tasks` is empty); curves and profiles take every curve
// and every paper table and have no parameters.
struct FigureSpec {
  std::string kind;     // filter_recall, thresholds, demo_counts, curves, profiles
  std::string name;     // file stem; "{task}" is filled in per task
  std::string caption;  // filter_recall: "{runs}" is the figure's number of runs
  std::vector<std::string> tasks{};
  std::vector<FigureNoise> noises{};
  std::string method{}, method_label{}, mode = "online";
  int clean = 0, perturbed = 0;
  std::vector<std::string> thresholds{};  // thresholds: one bar each, in order
  std::vector<int> clean_counts{};        // demo_counts: the x values
  std::vector<FigureSeries> series{};     // demo_counts: the lines
};

// One [[claim]]: a claim_registry() entry (report/claims.hpp) and the cells its check reads.
struct ClaimSpec {
  std::string name;
  std::string method{}, method_label{};  // the method the claim is about (its rows' label)
  std::string versus{}, versus_label{};  // the method it is compared with, if any
  std::string mode = "online", versus_mode{};  // versus_mode: the mode compared with `mode`
  ThresholdChoice threshold{};
  int clean = 0, perturbed = 0;
  std::vector<int> clean_counts{};  // ascending
  std::vector<std::string> tasks{}, noises{};
  std::set<std::string> undefined{};  // "task/noise" pairs of tasks × noises the task does not define
  std::string paper{};                // a reported_key (the paper's value the claim compares with), if any
};

}  // namespace dspbench::report
