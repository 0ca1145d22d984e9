// Nightly comparison of two results directories (baseline vs candidate).
//
// The decision is taken per artefact (paper table), not per cell: the statistic is the mean
// over the artefact's cells of mean(candidate) − mean(baseline), its one-sided p-value comes from
// a permutation test that swaps runs between the two sides within each cell (exact under "same
// distribution", whatever the number of seeds), and Holm's step-down across the artefacts keeps
// the run-level false-alarm rate at or below `alpha`. tests/report/gate_simulation_test.cpp
// measures that rate and the power on the quick grid's shape. Per-cell changes (IQM, bootstrap
// CI of the difference, probability of improvement, permutation p and Benjamini–Hochberg q) are
// reported as information only. Speed comes from Google Benchmark JSON.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "report/results_table.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

struct CompareOptions {
  double alpha = 0.05;        // run-level false-alarm rate of the artefact gate (Holm across artefacts)
  double margin = 0.0;        // tolerated drop of an artefact's mean success rate
  std::size_t permutations = 10000;  // Monte Carlo permutations per comparison (p = (1 + b) / (1 + permutations))
  std::size_t reps = 20000;   // bootstrap replicates for the per-cell difference CI (PoI uses 2000, rliable's README)
  double confidence = 0.95;
  uint64_t seed = 0;
  double speed_tolerance = 0.25;  // a benchmark slower by more than this fraction is a regression
  std::string baseline_bench, candidate_bench;  // Google Benchmark JSON; empty = DIR/micro.json if present
  std::vector<TableSpec> tables;  // what a row can belong to (the grid's: ReportLayout::tables)
  ResultNames names;              // what a row may name (ReportLayout::names)
};

// The tables of `tables` a result row's cell belongs to, the paper's tables first; "other" when
// none (e.g. the thresholds figure's non-default thresholds). A cell can belong to several.
std::vector<std::string> artefacts_of(const ResultRecord& r, const std::vector<TableSpec>& tables);

// One cell's scores on both sides, for the gate.
struct CellRuns {
  std::string cell;
  std::vector<std::string> artefacts;
  std::vector<double> baseline, candidate;
};

struct ArtefactVerdict {
  std::string artefact;
  int cells = 0;                         // cells present on both sides
  double baseline_mean = 0, candidate_mean = 0;  // means over cells of the per-cell mean
  double difference = 0;                 // candidate − baseline
  double p = 1, p_holm = 1;              // one-sided (a drop beyond margin), then Holm-adjusted
  bool regression = false;               // p_holm <= alpha
};

// The gate on in-memory scores: one shared set of within-cell permutations, Holm across artefacts.
// Deterministic for a given options.seed.
std::vector<ArtefactVerdict> artefact_gate(const std::vector<CellRuns>& cells, const CompareOptions& options);

// Holm's step-down and Benjamini–Hochberg adjustments (same order as the input).
std::vector<double> holm_adjust(const std::vector<double>& p);
std::vector<double> bh_adjust(const std::vector<double>& p);

struct CellComparison {
  std::string artefact;  // the first artefact the cell belongs to (see artefacts_of)
  std::string cell;      // task=… method=… clean=… perturbed=… noise=… threshold=… mode=…
  int baseline_runs = 0, candidate_runs = 0;
  double baseline_iqm = 0, candidate_iqm = 0;
  IntervalEstimate difference;   // IQM(candidate) − IQM(baseline)
  IntervalEstimate improvement;  // P(candidate > baseline)
  double p = 1, q = 1;           // one-sided permutation p for a drop; BH q over the cells (information)
  std::string status;  // "lower", "higher", "unchanged" (information); "missing in candidate"; "new in candidate"
  bool regression = false;  // only a cell missing in the candidate
};

struct SpeedComparison {
  std::string name;
  double baseline = 0, candidate = 0;  // real time, in the file's unit
  std::string unit;
  double ratio = 0;  // candidate / baseline
  bool regression = false;
  std::string note;  // why no ratio: missing, errored or not timed in the candidate (a regression), or the baseline unusable
};

struct Comparison {
  std::vector<ArtefactVerdict> artefacts;
  std::vector<CellComparison> cells;
  std::vector<SpeedComparison> speed;
  std::string speed_note;  // why speed was not compared, when it was not
  double alpha = 0.05;
  int regressions = 0;     // artefacts, lost cells and slow benchmarks
};

Comparison compare_results(const std::string& baseline_dir, const std::string& candidate_dir,
                           const CompareOptions& options = {});
std::vector<SpeedComparison> compare_benchmarks(const std::string& baseline_json, const std::string& candidate_json,
                                                double tolerance);

std::string comparison_text(const Comparison& c);
std::string comparison_json(const Comparison& c);

}  // namespace dspbench::report
