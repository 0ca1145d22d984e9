// Work the cells of a sweep share, done once; each saving keeps every number of every row:
//   stage 1  the cells whose methods share a first stage (MethodEntry::stage1: DSP's, whatever its
//            threshold or mode, and dsp_oracle's) under one stage1_key train it once: the job's
//            first cell trains it, the others start from its state in memory (Stage1State);
//   twins    dp(N, 0) takes its row from the run of dsp(N, 0) (gives_row_of);
//   demos    one clean set per (task, seed) and one perturbed set per (task, noise, seed), each
//            generated once at the largest size asked (benchmark/demo_cache.hpp).
// The first two make jobs of cells: a job runs in one worker, one cell after the other, and is
// never split across shards; jobs run side by side (--jobs).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "benchmark/grid.hpp"
#include "core/profile.hpp"

namespace dspbench {

struct SharedJob {
  // Indices into the planned cells, in the order they run (key order); the first trains the
  // shared stage 1 and the others start from it.
  std::vector<size_t> cells;
  // (the cell that runs, a cell whose row that run gives too): the second is in no job's `cells`.
  std::vector<std::pair<size_t, size_t>> twins;
};

// The jobs of `cells` (every one runnable, sorted by key as plan_cells gives them): a function
// of the cells and the profile alone, so every shard plans the same jobs.
std::vector<SharedJob> plan_jobs(const std::vector<PlannedCell>& cells, const Profile& profile);

// What the shared work saves by the cost model (estimated_cost_parts) for the runnable `cells`
// of one sweep process.
struct SharedCost {
  double cells_seconds = 0;  // every cell on its own: the sum of their cost_seconds
  int stage1_groups = 0;     // jobs whose stage 1 is trained once for two cells or more
  int stage1_saved = 0;      // stage 1s not trained
  double stage1_seconds = 0;
  int twins = 0;             // rows taken from another cell's run
  double twin_seconds = 0;
  int demo_cells = 0;        // cells that would generate their demonstrations
  int demo_sets = 0;         // sets generated instead
  double demo_seconds = 0;
  double seconds() const { return cells_seconds - stage1_seconds - twin_seconds - demo_seconds; }
};
SharedCost shared_cost(const std::vector<PlannedCell>& cells, const Profile& profile);

}  // namespace dspbench
