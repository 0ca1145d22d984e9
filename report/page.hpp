// The report a user reads: DIR/report/ with the paper's five tables (CSV, booktabs LaTeX),
// gnuplot figures (PNG + PDF), the claim check and one HTML page putting them together.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "report/claims.hpp"
#include "core/cell_store.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

struct ReportOptions {
  int reps = 50000;
  uint64_t seed = 0;
  std::string reported_csv;  // default: paper_numbers_path(), the data directory's paper/reported.csv
  bool paper = true;         // false (--no-paper): no paper numbers, and no reported.csv needed
  std::string gnuplot = "gnuplot";  // a program name or path; "" disables figures
};

struct ReportFiles {
  std::vector<std::string> files;   // everything written
  std::vector<std::string> notes;   // e.g. "gnuplot not found: figures skipped"
  std::string page;                 // DIR/report/report.html
  int tables = 0, figures = 0;
};

// The tables, figures and claims are `layout`'s (benchmark/grid_tables.hpp: report_layout of a grid).
ReportFiles write_report(const std::string& results_dir, const std::string& profile_name, const ReportLayout& layout,
                         const ReportOptions& options = {});

// config_hash → filter log of every DSP row that has one (FilterLogs: report/claims.hpp).
FilterLogs read_filter_logs(const CellStore& cells, const std::vector<ResultRecord>& results);
// One log's rows from its body (the text after the dspbench header line); `path` names it in errors.
std::vector<FilterPoint> parse_filter_log(const std::string& body, const std::string& path);

}  // namespace dspbench::report
