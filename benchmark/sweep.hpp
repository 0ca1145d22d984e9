// The harness: a grid of cells, each cached under a key of its full config and code version.
#pragma once

#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "core/profile.hpp"

namespace dspbench {

struct SweepOptions {
  std::string results_dir;
  int jobs = 1;           // cells at once, one core each
  bool dry_run = false;
  bool quiet = false;
};

struct SweepSummary {
  int total = 0, cached = 0, computed = 0, failed = 0;
  std::vector<std::string> failures;  // "cell: reason"
};

// The built-in grid: every cell the paper's tables need that existing tasks allow.
std::vector<CellConfig> paper_grid(const Profile& profile);

// Runs every cell not yet cached in results_dir/cells/, keeps going past failures, then writes
// results_dir/results.csv (every finished row, sorted by cell key).
SweepSummary run_sweep(const std::vector<CellConfig>& cells, const Profile& profile, const SweepOptions& options);

// Writes results_dir/tables/*.{csv,tex} from results_dir/results.csv; returns the files written.
std::vector<std::string> write_tables(const std::string& results_dir, const std::string& profile_name);

}  // namespace dspbench
