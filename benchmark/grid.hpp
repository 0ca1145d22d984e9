// A grid file declares each artefact of the paper (table or figure) as a set of cells.
// grids/paper.toml is the built-in one; its header documents the format.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "core/profile.hpp"
#include "report/results_table.hpp"

namespace dspbench {

// One declared cell (no seed yet) and where it appears.
struct GridCell {
  CellConfig config;              // seed unset; threshold already resolved ("paper" → mean/strict)
  std::string label;              // column label in the artefact's table, e.g. "Perturbed"
  std::string paper_key;          // report::reported_key form, or empty
  std::string skip_reason;        // empty when the cell can run with the registered tasks
  std::string declared_noise;     // as the grid names it: "trajectory" resolves per task (trajectory_type)
  // Noise "trajectory": the block's default type and its per-task exceptions (a table's trajectory
  // column is one setting with a type per task).
  std::string trajectory_default;
  std::map<std::string, std::string> trajectory_by_task;
  // Where the artefact's table (if it declares one) shows the cell: its templates filled in.
  std::string table_row, table_column;
};

// How an artefact's table is laid out ([artefact.table]; grids/paper.toml's header documents
// the keys). Rows and columns come from the cells' filled-in templates.
struct TableLayout {
  struct Aggregate {
    std::string row, category, paper;  // paper: a template with {row} and {column}
    std::vector<std::string> tasks;
  };
  struct Note {
    std::string row, column, text;
  };
  std::string caption;
  std::string row = "{task}", column = "{label}";
  std::vector<std::string> columns;  // the columns shown, in order (empty: every one, as declared)
  std::vector<std::string> pool;     // non-empty: each (row, column) pools these tasks' runs
  bool by_category = false;          // task rows grouped by the grid's [[category]], named in the first column
  bool paper_table = false;
  bool bold_per_column = false;
  std::vector<Aggregate> aggregates;
  std::vector<Note> notes;
};

struct Artefact {
  std::string name, kind, description;
  std::vector<GridCell> cells;    // in declaration order, without duplicates
  std::optional<TableLayout> table;  // how its paper-shaped table looks, if it has one
};

struct Grid {
  std::string source;             // file the grid came from
  std::vector<report::TaskCategory> categories;  // [[category]], in order
  std::vector<Artefact> artefacts;
  std::vector<report::FigureSpec> figures;  // [[figure]], in order
  std::vector<report::ClaimSpec> claims;    // [[claim]], in order
  std::string page_from;                    // page_from: the grid whose figures and claims these are ("" = its own)
  const Artefact& artefact(const std::string& name) const;  // throws naming the known ones
};

// Parses a grid; errors name the source file and line.
Grid parse_grid(const std::string& toml_text, const std::string& source);
// "paper" (or another name) loads grids/<name>.toml; anything ending in .toml is a path.
Grid load_grid(const std::string& name_or_path);
std::string grids_directory();

// What a result row may name: the registered tasks and the paper's (a grid may declare one before
// it is registered), methods, noises and thresholds ("none" for rows without).
report::ResultNames result_names();

// Why a cell cannot run with the tasks registered today, or "" when it can.
std::string skip_reason(const CellConfig& config);

// A cell × seed of the sweep: unique by key, however many artefacts declare it.
struct PlannedCell {
  CellConfig config;
  std::string key;                     // cell_key(config, profile)
  std::vector<std::string> artefacts;  // every artefact that declares it
  std::string skip_reason;
  double cost_seconds = 0;             // estimated_cpu_seconds
};

// The unique cells × profile seeds of the grid (or of one artefact when `only` is set), sorted by key.
std::vector<PlannedCell> plan_cells(const Grid& grid, const Profile& profile, const std::string& only = "");

// Shard `index` (1-based) of `count`: the jobs of the runnable cells (benchmark/shared_work.hpp:
// cells that share work are one job, never split) in the key order of their first cells, dealt
// round robin; skipped cells stay in every shard's list so each shard reports them.
std::vector<PlannedCell> shard_cells(const std::vector<PlannedCell>& cells, const Profile& profile, int index, int count);
// Parses "I/N" (1 <= I <= N); throws naming --shard.
std::pair<int, int> parse_shard(const std::string& text);

// Cost model: CPU-seconds for one cell × seed run on its own, from per-step times measured on
// the development machine (2-vCPU Zen 5, one thread per cell): a method's training and policy
// call in its registry entry (benchmark/methods.cpp; offline DSP is charged one scoring pass over
// its droppable rows, online DSP one per stage-2 batch), a task's env step in its own
// (envs/registry.cpp), the per-cell overhead in grid.cpp. With eval_every, one evaluation per
// checkpoint, and a checkpoint at the last step is the final evaluation, not one more.
double estimated_cpu_seconds(const CellConfig& config, const Profile& profile);
// Its parts, so that the sweep's shared work (benchmark/shared_work.hpp: shared_cost) can take
// off what a cell does not run itself: demonstrations generated once per set, a shared stage 1,
// a twin's row given by another cell's run.
struct CostParts {
  double overhead = 0, train = 0, demos = 0, evaluation = 0;
  // Of train and evaluation: the method's shared stage 1 (MethodEntry::stage1) and its checkpoints.
  double stage1 = 0;
  double total() const { return overhead + train + demos + evaluation; }
};
CostParts estimated_cost_parts(const CellConfig& config, const Profile& profile);
// Generating `clean` clean and `perturbed` perturbed episodes of `task` (as estimated_cpu_seconds).
double estimated_demo_seconds(const std::string& task, int clean, int perturbed);

// Bytes a cell holds at its peak, estimated from what grows with the profile: the diffusion
// network's workspace, batch_size × (28 hidden_dim + 17.5 emb_dim) floats (the layout of
// diffusion/pearce_network.cpp; twice for a method with a filter, which samples a scoring batch
// beside the training one), its parameters with gradients, moments and EMA, and 256 MiB for the
// rest. An upper estimate for BC. Measured at batch 16384, hidden = emb = 2048: 6.5 GB (dp) and
// 12.2 GB (dsp) peak RSS; this gives 7.0 and 13.1.
double estimated_peak_bytes(const CellConfig& config, const Profile& profile);
// Throws Error before any work when `jobs` of the runnable `cells` at once would need more memory
// than the machine has, naming `profile_flag`'s value, the sizes behind the estimate and --jobs.
// Returns the largest cell's estimate.
double demand_memory_for(const std::vector<PlannedCell>& cells, const Profile& profile, int jobs,
                         const std::string& profile_flag);
// The machine's physical memory in bytes.
double physical_memory_bytes();

}  // namespace dspbench
