// The harness: the cells of a grid, each cell × seed cached under a key of its full config and
// the code version (results_dir/cells/<key>.csv, written atomically, checksummed).
#pragma once

#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "benchmark/grid.hpp"
#include "core/profile.hpp"

namespace dspbench {

struct SweepOptions {
  std::string results_dir;
  int jobs = 1;            // cells at once, one core each
  bool quiet = false;      // no progress lines
  bool collect_only = false;  // compute nothing; only merge what is finished into results.csv
  bool retry_failed = false;  // recompute cached cells whose row has status "failed"
  // Work the cells share done once (benchmark/shared_work.hpp); false runs every cell on its own,
  // to the same rows.
  bool share_work = true;
  size_t demo_cache_bytes = size_t{512} << 20;  // demonstration sets held at once (benchmark/demo_cache.hpp)
};

struct SweepSummary {
  int total = 0, skipped = 0, cached = 0, computed = 0, failed = 0, missing = 0;
  int recomputed_corrupt = 0;           // cell files that were partial or corrupt (or lost their filter log)
  int cached_failed = 0;                // cached rows with status "failed", not rerun (no --retry-failed)
  int retried = 0;                      // cached failed rows rerun (--retry-failed)
  int stale_temporaries = 0;            // temporaries of dead writers removed
  std::vector<std::string> failures;    // "cell: reason" (cached failures included)
  std::vector<std::string> skips;       // "cell: reason"
  int results_rows = 0;                 // rows written to results.csv
  // The work shared (benchmark/shared_work.hpp): cells that started from a stage 1 another cell
  // of their job trained, rows taken from another cell's run, and demonstration sets generated
  // for the cells that asked for theirs (DemoCache).
  int shared_stage1 = 0, twin_rows = 0, demo_sets = 0, demo_cells = 0;
};

// A cell file is a dspbench "cell" file (core/file_format.hpp): a CSV header and one row, with
// its checksum in the sidecar <key>.csv.meta.json (or, written before sidecars, in a header
// line). Returns false for a missing, partial or corrupt file, one whose config_hash is not `key`,
// or one that logged its filter while that log (<key>.filter.csv) is missing or damaged (the sweep
// recomputes it); throws for a newer format version.
bool read_cell_file(const std::string& path, const std::string& key, std::string& header, std::string& row);
// The older, sealed-in-line text of a cell file (still read; the sweep now writes a sidecar).
std::string cell_file_text(const ResultRow& row);
// results/cells/<key>.csv → results/cells/<key>.filter.csv
std::string filter_log_path(const std::string& cell_path);
// <cell>.curve.csv: success along training of a profile with eval_every.
std::string curve_path(const std::string& cell_path);

// Runs every runnable cell of `cells` not yet cached, keeps going past failures, then writes
// results_dir/results.csv: every finished row of a cell of `grid` (the whole grid's cells),
// sorted by key — whichever process (shard, node) computed it.
SweepSummary run_sweep(const std::vector<PlannedCell>& cells, const std::vector<PlannedCell>& grid,
                       const Profile& profile, const SweepOptions& options);
// The merge step alone; returns the number of rows written. A cell file whose row is not the
// planned cell's (one planted under a real key with another task) is left out.
int write_results_csv(const std::string& results_dir, const std::vector<PlannedCell>& grid);

// The --dry-run text: per-artefact runnable/skipped counts and estimated CPU-hours.
std::string dry_run_report(const Grid& grid, const std::vector<PlannedCell>& cells, const Profile& profile,
                           const std::string& only, int shard_index, int shard_count);

// Writes results_dir/artefacts/<name>.csv (one row per declared cell: runs, IQM with a
// stratified-bootstrap 95% CI, the paper's value) and, for a figure, its data file(s).
// Returns the files written; `missing` counts runnable cells without a finished row.
// `compare_paper` false (--no-paper): no paper column values, and reported.csv is not needed.
std::vector<std::string> write_artefact(const Grid& grid, const std::string& name, const std::string& results_dir,
                                        const Profile& profile, int& missing, bool compare_paper = true);

// Writes results_dir/tables/<name>.{csv,tex} for every artefact of `grid` with an [artefact.table]
// (only `only`'s when it is set) from results_dir/results.csv; returns the files written.
std::vector<std::string> write_tables(const Grid& grid, const std::string& results_dir, const std::string& profile_name,
                                      const std::string& only = "", bool compare_paper = true);

// The same files as (path, sealed text), computed without writing anything: every input is read
// and checked first, so a damaged input stops a report before any of its files changed.
using RenderedFiles = std::vector<std::pair<std::string, std::string>>;
RenderedFiles render_artefact(const Grid& grid, const std::string& name, const std::string& results_dir,
                              const Profile& profile, int& missing, bool compare_paper = true);
RenderedFiles render_tables(const Grid& grid, const std::string& results_dir, const std::string& profile_name,
                            const std::string& only = "", bool compare_paper = true);
std::vector<std::string> write_rendered(const RenderedFiles& files);

}  // namespace dspbench
