// result rows → aggregates → tables: IQM over seeds with stratified-bootstrap 95% CIs, next
// to the paper's own numbers (../shared/paper/reported.csv).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace dspbench::report {

// The identifying columns and the score of one result row.
struct ResultRecord {
  std::string task, method, noise, threshold, mode, status;
  int clean = 0, perturbed = 0;
  uint64_t seed = 0;
  double success_rate = 0;  // a failed (diverged) run is scored 0 and kept
};

// Reads a results CSV written by the suite; errors name the file and the line.
std::vector<ResultRecord> read_results(const std::string& path);

struct PaperValue {
  std::string value;  // as printed ("--" for an empty cell)
  std::string ci;
};
// (table, row, column) → value, from reported.csv.
std::map<std::string, PaperValue> read_reported(const std::string& path);
std::string reported_key(const std::string& table, const std::string& row, const std::string& column);

// One cell of a comparison table: which rows it aggregates and where the paper reports it.
struct TableCell {
  std::string setting;       // e.g. "N=100, clean"
  std::string method_label;  // e.g. "Perturbed"
  std::string task, method, noise;
  int clean = 0, perturbed = 0;
  std::string paper_key;     // reported_key(...) or empty when the paper has no such cell
  std::string paper_note;    // e.g. another table printing a different value for the same setting
};

struct TableSpec {
  std::string name;      // file stem
  std::string caption;
  std::vector<TableCell> cells;
};

struct AggregatedCell {
  TableCell cell;
  int runs = 0;
  double iqm = 0, ci_low = 0, ci_high = 0;
  bool has_paper = false;
  double paper = 0;
  std::string paper_ci;
};

std::vector<AggregatedCell> aggregate_table(const TableSpec& spec, const std::vector<ResultRecord>& results,
                                            const std::map<std::string, PaperValue>& reported, uint64_t seed,
                                            int reps = 50000);
std::string table_csv(const std::vector<AggregatedCell>& cells);
std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const std::string& profile);

// The issue-2 table: BC, Perturbed and DSP on NeedleReach, Gaussian (25,25) and 100 clean.
TableSpec needle_reach_table();

}  // namespace dspbench::report
