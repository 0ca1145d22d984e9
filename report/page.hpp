// The report a user reads: DIR/report/ with the paper's five tables (CSV, booktabs LaTeX),
// gnuplot figures (PNG + PDF), the claim check and one HTML page putting them together.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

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

ReportFiles write_report(const std::string& results_dir, const std::string& profile_name,
                         const ReportOptions& options = {});

// ---- Claims ------------------------------------------------------------------------------

struct ClaimCheck {
  std::string claim;    // the paper's wording, shortened
  std::string verdict;  // "reproduced", "not reproduced", "inconclusive"
  std::string evidence; // our numbers with their CIs (or what is missing)
};

// A filter log row (DIR/cells/<config_hash>.filter.csv).
struct FilterPoint {
  double step = 0, recall = 0, accuracy = 0;
};
// config_hash → log; rows without a log are absent.
using FilterLogs = std::map<std::string, std::vector<FilterPoint>>;
FilterLogs read_filter_logs(const std::string& cells_dir, const std::vector<ResultRecord>& results);

std::vector<ClaimCheck> check_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs,
                                     uint64_t seed, int reps);
// The paper's internal inconsistencies, computed from reported.csv.
std::vector<std::string> paper_inconsistencies(const std::map<std::string, PaperValue>& reported);

}  // namespace dspbench::report
