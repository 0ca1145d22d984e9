// Nightly comparison of two results directories (baseline vs candidate): per cell and per
// artefact (paper table), the change in IQM with a bootstrap CI of the difference and the
// probability of improvement with its CI; speed from Google Benchmark JSON.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "report/stats.hpp"

namespace dspbench::report {

struct CompareOptions {
  double margin = 0.0;        // regression: the difference CI lies entirely below −margin
  std::size_t reps = 20000;   // bootstrap replicates for the difference (PoI uses 2000, rliable's README)
  double confidence = 0.95;
  uint64_t seed = 0;
  double speed_tolerance = 0.25;  // a benchmark slower by more than this fraction is a regression
  std::string baseline_bench, candidate_bench;  // Google Benchmark JSON; empty = DIR/micro.json if present
};

struct CellComparison {
  std::string artefact;  // paper table name, "results" for a cell no table uses; "<table>" rows aggregate
  std::string cell;      // task=… method=… clean=… perturbed=… noise=… threshold=… mode=…, or "aggregate"
  int baseline_runs = 0, candidate_runs = 0, tasks = 1;
  double baseline_iqm = 0, candidate_iqm = 0;
  IntervalEstimate difference;  // IQM(candidate) − IQM(baseline)
  IntervalEstimate improvement;  // P(candidate > baseline)
  std::string status;  // "regression", "improvement", "unchanged", "missing in candidate", "new in candidate"
  bool regression = false;
};

struct SpeedComparison {
  std::string name;
  double baseline = 0, candidate = 0;  // real time, in the file's unit
  std::string unit;
  double ratio = 0;  // candidate / baseline
  bool regression = false;
};

struct Comparison {
  std::vector<CellComparison> cells;
  std::vector<SpeedComparison> speed;
  std::string speed_note;  // why speed was not compared, when it was not
  int regressions = 0;
};

Comparison compare_results(const std::string& baseline_dir, const std::string& candidate_dir,
                           const CompareOptions& options = {});
std::vector<SpeedComparison> compare_benchmarks(const std::string& baseline_json, const std::string& candidate_json,
                                                double tolerance);

std::string comparison_text(const Comparison& c);
std::string comparison_json(const Comparison& c);

}  // namespace dspbench::report
