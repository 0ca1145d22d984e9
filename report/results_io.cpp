// Reading results.csv and the paper's numbers (paper/reported.csv) into the records tables use.
#include "report/results_table.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <algorithm>
#include <sstream>
#include <string>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/provenance.hpp"
#include "core/text.hpp"

namespace dspbench::report {

std::vector<ResultRecord> read_results(const std::string& path, const ResultNames& names) {
  DSP_DEMAND(file_exists(path), "cannot read results '" << path << "': no such file");
  const file_format::Contents file = file_format::read_checked(path, "results");
  return parse_results(file.body, path, file.header_lines, names);
}

std::string result_name_problem(const std::string& column, const std::string& value, const ResultNames& names) {
  static const std::vector<std::string> none, modes = {"online", "offline", "none"}, statuses = {"ok", "failed"};
  const std::vector<std::string>& known = column == "task"        ? names.tasks
                                          : column == "method"    ? names.methods
                                          : column == "noise"     ? names.noises
                                          : column == "threshold" ? names.thresholds
                                          : column == "mode"      ? modes
                                          : column == "status"    ? statuses
                                                                  : none;
  if (!text::is_plain_name(value))
    return column + " '" + text::printable(value) + "' is not a name dspbench writes (" + text::kPlainNameRule + ")";
  if (!known.empty() && std::find(known.begin(), known.end(), value) == known.end())
    return unknown_name_message(column, value, known);
  return "";
}

namespace {
// The identifying names of a row, checked as the file is read: `at` is "file:line".
void check_names(const ResultRecord& r, const std::string& at, const ResultNames& names) {
  const std::pair<const char*, const std::string*> columns[] = {
      {"task", &r.task}, {"method", &r.method}, {"noise", &r.noise}, {"threshold", &r.threshold}, {"mode", &r.mode},
      {"status", &r.status}, {"config_hash", &r.config_hash}, {"profile", &r.profile}};
  for (const auto& [column, value] : columns) {
    // The key names the row's files in cells/; the profile reaches captions. Both may be absent.
    if (value->empty() && (std::string(column) == "config_hash" || std::string(column) == "profile")) continue;
    const std::string problem = result_name_problem(column, *value, names);
    DSP_DEMAND(problem.empty(), at << ": " << problem);
  }
}
}  // namespace

std::vector<ResultRecord> parse_results(const std::string& body, const std::string& path, int header_lines,
                                        const ResultNames& names) {
  std::vector<ResultRecord> out;
  try {
    io::CSVReader<17, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), body.data(),
                                                                               body.data() + body.size());
    in.read_header(io::ignore_extra_column | io::ignore_missing_column, "task", "method", "clean", "perturbed", "noise",
                   "threshold", "mode", "seed", "success_rate", "status", "eval_episodes", "config_hash", "filter_clean",
                   "stage2_kept_fraction", "stage2_perturbed_kept_fraction", "stage2_threshold_mean", "profile");
    for (const char* required :
         {"task", "method", "clean", "perturbed", "noise", "threshold", "mode", "seed", "success_rate", "status"})
      DSP_DEMAND(in.has_column(required), "cannot read results '" << path << "': no column '" << required << "'");
    ResultRecord r;
    std::string seed, episodes, filter_clean, kept, perturbed_kept, gamma;
    auto number_or_nan = [](const std::string& s) { return s.empty() ? NAN : std::stod(s); };
    while (in.read_row(r.task, r.method, r.clean, r.perturbed, r.noise, r.threshold, r.mode, seed, r.success_rate,
                       r.status, episodes, r.config_hash, filter_clean, kept, perturbed_kept, gamma, r.profile)) {
      std::ostringstream at;
      at << path << ":" << in.get_file_line() + header_lines;
      check_names(r, at.str(), names);
      r.seed = std::stoull(seed);
      r.eval_episodes = episodes.empty() ? 0 : std::stoi(episodes);
      DSP_DEMAND(filter_clean.empty() || filter_clean == "true" || filter_clean == "false",
                 path << ":" << in.get_file_line() + header_lines << ": filter_clean must be true or false, got '"
                      << filter_clean << "'");
      r.filter_clean = filter_clean == "true";
      r.stage2_kept_fraction = number_or_nan(kept);
      r.stage2_perturbed_kept_fraction = number_or_nan(perturbed_kept);
      r.stage2_threshold = number_or_nan(gamma);
      DSP_DEMAND(std::isfinite(r.success_rate) && r.success_rate >= 0 && r.success_rate <= 1,
                 path << ":" << in.get_file_line() + header_lines << ": success_rate " << r.success_rate
                      << " is not in [0, 1]");
      if (r.status != "ok") r.success_rate = 0.0;  // failed runs count as 0, never dropped
      out.push_back(r);
      episodes.clear();
      r.config_hash.clear();
      r.profile.clear();
      filter_clean.clear(), kept.clear(), perturbed_kept.clear(), gamma.clear();
    }
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read results '" << path << "': " << e.what());
  } catch (const std::logic_error&) {  // std::stoull/stoi: not a number, or out of range
    DSP_FAIL("cannot read results '" << path << "': a seed or eval_episodes is not an integer");
  }
  return out;
}

std::string reported_key(const std::string& table, const std::string& row, const std::string& column) {
  return table + "|" + row + "|" + column;
}

std::map<std::string, PaperValue> read_reported(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read the paper's numbers '" << path << "': no such file");
  return parse_reported(file_format::read_input(path), path);
}

std::map<std::string, PaperValue> parse_reported(const std::string& body, const std::string& path) {
  std::map<std::string, PaperValue> out;
  try {
    io::CSVReader<5, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), body.data(),
                                                                              body.data() + body.size());
    in.read_header(io::ignore_no_column, "table", "row", "column", "value", "ci");
    std::string table, row, column, value, ci;
    while (in.read_row(table, row, column, value, ci)) out[reported_key(table, row, column)] = {value, ci};
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read the paper's numbers '" << path << "': " << e.what());
  }
  return out;
}

std::string paper_numbers_path() { return data_path("paper/reported.csv"); }

std::map<std::string, PaperValue> paper_numbers(bool compare, const std::string& path) {
  if (!compare) return {};
  const std::string p = path.empty() ? paper_numbers_path() : path;
  DSP_DEMAND(file_exists(p), "cannot read the paper's numbers '"
                                 << p << "': no such file (it ships in paper/ of the repository and is installed "
                                 << "with the suite; pass --no-paper to write tables without the paper's numbers)");
  return read_reported(p);
}

}  // namespace dspbench::report
