// One cell of the grid: generate data → train → evaluate → one result row.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/provenance.hpp"
#include "benchmark/evaluator.hpp"

namespace dspbench {

struct CellConfig {
  std::string task;
  std::string method;
  int clean = 0;
  int perturbed = 0;
  std::string noise = "none";
  std::string threshold = "mean";  // recorded as "none" for methods without a filter
  std::string mode = "online";
  bool filter_clean = false;       // TrainOptions::filter_clean: only D̃ is filtered by default
  uint64_t seed = 1;

  // Checks names and counts; throws Error naming the offending flag.
  void validate() const;
  // The columns that identify the cell, in the result file's order.
  KeyValues identity() const;
};

// An ordered row of named values; the CSV header is the list of names.
struct ResultRow {
  KeyValues columns;
  std::string get(const std::string& name) const;
};

// One checkpoint of success along training (Profile::eval_every).
struct CurvePoint {
  int step = 0;
  EvalResult eval;
  // A policy that returned NaN/Inf scores 0, as the row of a failed run does.
  double success_rate() const { return eval.non_finite_action_step > 0 ? 0.0 : eval.success_rate(); }

  // For the cell's snapshots (core/snapshot.hpp): every field of the point and of its EvalResult.
  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& p) {
    io(p.step, p.eval.episodes, p.eval.successes, p.eval.non_finite_episodes, p.eval.mean_return,
       p.eval.non_finite_action_step);
  }
};

struct CellRun {
  ResultRow row;
  std::vector<FilterMetrics> filter_log;
  std::vector<MethodLog> logs;    // the method's own files beside the row (the row's method_logs lists them)
  std::vector<CurvePoint> curve;  // empty unless the profile's eval_every is set
  bool from_shared_stage1 = false;  // it started from CellSharing::stage1
};

// Whether the last three checkpoints lie within `tolerance` of each other, past half of the
// `planned` schedule (a curve at 0 early in training is not a plateau; for DSP, half is the end
// of stage 1).
bool curve_is_flat(const std::vector<CurvePoint>& curve, double tolerance, int planned_steps);

// A pure function of (config, profile, code version), apart from the wall_seconds column.
// A diverging run is returned as a row with status "failed" and the cause, never dropped.
// `given` (optional): train on these demonstrations instead of generating them (`train --dataset`).
// `snapshot_path` (optional; CellStore::resume_path): with the profile's eval_every, a snapshot
// of the run is written there at every checkpoint, and a run that finds a snapshot of this cell
// there continues from it, to the same row, curve and filter log as a run never interrupted
// (method_options then ends in "resumed_from_step=<step>;"). A snapshot that cannot be used is
// reported on stderr and ignored. Removing it once the row is stored is the caller's part.
struct DemoSet;
CellRun run_cell(const CellConfig& config, const Profile& profile, int threads, const DemoSet* given = nullptr,
                 const std::string& snapshot_path = "");

// A run's state at the end of its first stage (MethodEntry::stage1, DSP's stage 1), in memory:
// the step, the curve so far and the method's part as a snapshot holds it (core/snapshot.hpp).
struct Stage1State {
  int step = 0;  // 0: none kept
  std::vector<CurvePoint> curve;
  std::string method_state;
};

// What a cell shares with other cells of a sweep (benchmark/shared_work.hpp); all optional.
struct CellSharing {
  const DemoSet* demos = nullptr;       // its demonstrations (run_cell's `given`)
  // Continue from this state (another cell's stage 1, shared: stage1_key) instead of training the
  // stage; the cell's own snapshot is used instead when it has got further. Its rows carry no
  // resume mark: nothing of them depends on where the stage was trained.
  const Stage1State* stage1 = nullptr;
  Stage1State* keep_stage1 = nullptr;   // where to keep this run's state at the end of its stage 1
  std::vector<CellConfig> twins;        // cells whose rows this run gives too (gives_row_of)
};
// The cell's run, then one per twin in order: each with its own identity, method columns,
// method_options and key, and every other column as its own run would have written it.
std::vector<CellRun> run_cells(const CellConfig& config, const Profile& profile, int threads,
                               const std::string& snapshot_path, const CellSharing& sharing);

// Whether a run of `run` gives `twin`'s row, bit for bit: dsp on clean data only (Ñ = 0, only D̃
// filtered) is dp on the same clean data when its two stages add up to dp's steps, since stage 2
// has nothing to filter and continues the same stream over the same rows
// (tests/benchmark/shared_work_test.cpp proves it at a small profile).
bool gives_row_of(const CellConfig& run, const CellConfig& twin, const Profile& profile);
// The key of a cell's shared stage 1: every column of cell_key but the method (of one
// MethodEntry::stage1), the threshold and the mode; "" for a method without a shared stage 1.
std::string stage1_key(const CellConfig& config, const Profile& profile);

// The demonstrations a cell generates (run_cell without `given`).
struct DemoOptions;
DemoOptions demo_options_for(const CellConfig& config, const Profile& profile, int threads);

// Hash of everything that determines the row (config, profile, code version).
std::string cell_key(const CellConfig& config, const Profile& profile);
// Throws Error when `profile` cannot train on this machine: precision = "bf16" on a CPU (or a
// build) without AVX-512 BF16 (nn/gemm.hpp). `where`: the profile as the user named it.
void demand_profile_runs_here(const Profile& profile, const std::string& where);

std::string to_csv(const std::vector<ResultRow>& rows);
std::string filter_log_csv(const std::vector<FilterMetrics>& log);
std::string curve_csv(const std::vector<CurvePoint>& curve);
std::string csv_escape(const std::string& field);

}  // namespace dspbench
