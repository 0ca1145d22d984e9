// result rows → aggregates → tables: IQM over seeds with stratified-bootstrap 95% CIs, next
// to the paper's own numbers (paper/reported.csv of the data directory, core/data_dir.hpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "report/declarations.hpp"

namespace dspbench::report {

// The identifying columns and the score of one result row.
struct ResultRecord {
  std::string task, method, noise, threshold, mode, status;
  std::string profile;  // the profile's name; empty when the column is absent
  int clean = 0, perturbed = 0;
  uint64_t seed = 0;
  double success_rate = 0;  // a failed (diverged) run is scored 0 and kept
  int eval_episodes = 0;    // 0 when the column is absent
  std::string config_hash;  // empty when the column is absent
  // DSP: which reading filtered (every row the suite writes names it; a file without the column
  // is read as the default, only D̃), and what stage 2 kept (NaN when absent or not DSP).
  bool filter_clean = false;
  double stage2_kept_fraction = NAN, stage2_perturbed_kept_fraction = NAN, stage2_threshold = NAN;
  // A row of a method with a stage-2 filter (DSP, or any method registered with `filters`): the
  // suite writes threshold and mode "none" for every other method, so the report needs no list of
  // method names to tell them apart.
  bool filtered() const { return mode != "none"; }
};

// The names the identifying columns of a result row may hold: the registries' (result_names() in
// benchmark/grid_tables.hpp fills it; report/ knows no registry). A results directory may be
// someone else's, and these names reach file names, gnuplot scripts and LaTeX, so a row naming
// anything else is refused where it is read. Empty lists check only what every such name is (a
// plain name, text::is_plain_name); mode and status are always one of the suite's.
struct ResultNames {
  std::vector<std::string> tasks, methods, noises, thresholds;  // noises and thresholds include "none"
};

// What is wrong with `value` in the identifying column `column` (task, method, noise, threshold,
// mode, status; any other column: the plain-name rule only), or "".
std::string result_name_problem(const std::string& column, const std::string& value, const ResultNames& names);

// Reads a results CSV written by the suite; errors name the file and the line (and the offending
// name, checked against `names`).
std::vector<ResultRecord> read_results(const std::string& path, const ResultNames& names = {});
// The CSV text of a results file without its dspbench header line (`header_lines` is added to
// line numbers in messages); what read_results parses after checking the header.
std::vector<ResultRecord> parse_results(const std::string& body, const std::string& path, int header_lines = 0,
                                        const ResultNames& names = {});

struct PaperValue {
  std::string value;  // as printed ("--" for an empty cell)
  std::string ci;
};
// (table, row, column) → value, from reported.csv.
std::map<std::string, PaperValue> read_reported(const std::string& path);
// The same from the file's text (after any dspbench header line); `path` names it in errors.
std::map<std::string, PaperValue> parse_reported(const std::string& body, const std::string& path);
// The paper's numbers the suite ships: <data directory>/paper/reported.csv.
std::string paper_numbers_path();
// What tables compare against: read_reported(`path`, or paper_numbers_path() when empty). A
// missing file is an Error naming it and --no-paper; `compare` false (--no-paper) reads nothing.
std::map<std::string, PaperValue> paper_numbers(bool compare, const std::string& path = "");
std::string reported_key(const std::string& table, const std::string& row, const std::string& column);

// One cell of a comparison table: which rows it aggregates and where the paper reports it.
struct TableCell {
  std::string setting;       // e.g. "N=100, clean"
  std::string method_label;  // e.g. "Perturbed"
  std::string task, method, noise;
  int clean = 0, perturbed = 0;
  std::string paper_key;     // reported_key(...) or empty when the paper has no such cell
  std::string paper_note;    // e.g. another table printing a different value for the same setting
  std::string threshold = "mean", mode = "online";  // matched for dsp only
  std::vector<std::string> tasks{};  // non-empty: an aggregate over these tasks (task is then ignored)
  std::string category{};          // e.g. "PSM"; printed once per group in the first column
  bool filter_clean = false;       // matched for dsp only (TrainOptions::filter_clean)
  // Per-task noise where a setting means different types per task (the paper's trajectory
  // column: Type 2 for PegTransfer, Type 1 elsewhere); `noise` for every task not listed.
  std::map<std::string, std::string> task_noise{};
  const std::string& noise_of(const std::string& task) const {
    const auto it = task_noise.find(task);
    return it == task_noise.end() ? noise : it->second;
  }
};

// The result rows one cell aggregates (any method: dsp rows also need threshold and mode).
bool cell_matches(const TableCell& cell, const ResultRecord& r, const std::string& task);

struct TableSpec {
  std::string name;      // file stem
  std::string caption;
  std::vector<TableCell> cells;
  bool bold_per_column = false;  // best value per column (e.g. demo_counts) instead of per row
  bool paper_table = false;      // one of the paper's five tables (reported.csv's `table`); the
                                 // performance profiles cover these
};

// What captions state about the runs behind a table.
struct TableContext {
  std::string profile;
  std::vector<uint64_t> seeds;
  int eval_episodes = 0;
};
// Seeds and evaluation episodes as found in the result rows.
TableContext context_from_results(const std::string& profile, const std::vector<ResultRecord>& results);

struct AggregatedCell {
  TableCell cell;
  int runs = 0;                      // runs per task (common seeds) behind the value
  int failed = 0;                    // of those runs (over tasks): failed (diverged) ones, counted as 0
  int n_tasks = 0, tasks_expected = 1;  // aggregates: tasks with runs / tasks asked for
  double iqm = 0, ci_low = 0, ci_high = 0;
  bool has_paper = false;
  double paper = 0;
  std::string paper_ci;
  // DSP: the mean over the cell's runs of what stage 2 kept (NaN without DSP rows that say), the
  // mean γ, and the mark they earn (stage2_mark).
  double stage2_kept = NAN, stage2_perturbed_kept = NAN, stage2_threshold = NAN;
  std::string mark;
  // The same statistic over the same runs (× tasks) of each run's best checkpoint (its curve's
  // highest success rate, the final one included: report/curves.hpp, best_checkpoints); NaN
  // unless every ok run behind the value has a curve. Not the verdict: a max over checkpoints.
  double best_checkpoint = NAN;
};

// A DSP cell whose runs kept under 1 % of their stage-2 samples "saw no data" in stage 2 (the
// stage-1 policy under another name); one that kept under 1 % of D̃'s samples "kept no D̃" (DSP is
// then training on D alone). Empty otherwise.
std::string stage2_mark(double kept, double perturbed_kept);
constexpr double kStage2NoDataBelow = 0.01;

// Every DSP setting (task, noise, mix, threshold, mode, reading) of `results` that earns a
// stage2_mark, as one sentence each with its runs' mean kept fractions and mean γ: what the claim
// check and the page's list of findings say about a filter that collapsed.
std::vector<std::string> filter_collapses(const std::vector<ResultRecord>& results);

// What a cell's bootstrap stream is keyed by: method, noise, mix (threshold and mode for DSP)
// and the tasks with runs. Labels and table names do not enter it.
std::string aggregation_identity(const TableCell& cell, const std::vector<std::string>& tasks);

// `seed` is the root of every cell's stream (see aggregation_identity). `best_checkpoints`
// (config_hash → the run's best checkpoint) fills AggregatedCell::best_checkpoint.
std::vector<AggregatedCell> aggregate_table(const TableSpec& spec, const std::vector<ResultRecord>& results,
                                            const std::map<std::string, PaperValue>& reported, uint64_t seed,
                                            int reps = 50000, const std::map<std::string, double>& best_checkpoints = {});
std::string table_csv(const std::vector<AggregatedCell>& cells);
std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const std::string& profile);
std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const TableContext& context);
// An HTML <table> of the same content (for the report page).
// Text for HTML content and attribute values (<, >, & and ").
std::string html_escape(const std::string& s);
std::string table_html(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const TableContext& context);
// The sentence every caption ends with: profile, seeds, episodes, what the interval is.
std::string caption_protocol(const TableContext& context);
// A table's files, DIR/<name>.csv and DIR/<name>.tex, as (path, sealed text) in write order: the one
// writer of table files, for `dspbench sweep` and `report` (results/tables) and `dspbench page`
// (results/report/tables).
std::vector<std::pair<std::string, std::string>> table_files(const TableSpec& spec, const std::vector<AggregatedCell>& cells,
                                                             const TableContext& context, const std::string& dir);

// A group of tasks as the paper's tables print them (ECM, PSM, Bi-PSM), in table order.
struct TaskCategory {
  std::string name;
  std::vector<std::string> tasks;
};

// What the report renders, as a grid declares it (benchmark/grid_tables.hpp builds it from the
// grid's [[category]], [artefact.table], [[figure]] and [[claim]] sections): the task groups,
// every table, figure and claim, in the grid's order. Nothing in report/ declares one of its own.
struct ReportLayout {
  ResultNames names{};  // what result rows may name (checked when the page reads them)
  std::vector<TaskCategory> categories;
  std::vector<TableSpec> tables;
  std::vector<FigureSpec> figures{};
  std::vector<ClaimSpec> claims{};
  // Task → the action dimensions that command a jaw (TaskSpec::jaw_dims, filled by
  // benchmark's report_layout: the report does not link the tasks), for the filter diagnosis.
  std::map<std::string, std::vector<int>> jaw_dims{};
  // The paper's own tables (TableSpec::paper_table), in order.
  std::vector<TableSpec> paper_tables() const {
    std::vector<TableSpec> out;
    for (const auto& t : tables)
      if (t.paper_table) out.push_back(t);
    return out;
  }
};

}  // namespace dspbench::report
