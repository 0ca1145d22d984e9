#include "report/scores.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/rng.hpp"
#include "core/text.hpp"

namespace dspbench::report {

namespace {
bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  try {
    size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size();
  } catch (const std::exception&) {
    return false;
  }
}
bool parse_seed(const std::string& text, uint64_t& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    out = std::stoull(text);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace

std::map<std::string, MethodScores> read_scores(const std::string& path) {
  std::error_code ec;
  DSP_DEMAND(file_exists(path), "cannot read scores '" << path << "': "
                                                        << (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  return parse_scores(read_file(path), path);
}

std::map<std::string, MethodScores> parse_scores(const std::string& file_text, const std::string& path) {
  DSP_DEMAND(file_text.find_first_not_of(" \t\r\n") != std::string::npos,
             "cannot read scores '" << path << "': the file is empty (expected a header with method,task,seed,score)");
  int header_lines = 0;  // a score CSV the suite wrote carries a dspbench header line; a user's need not
  const std::string text = file_format::unseal_input(file_text, path, &header_lines);
  struct Entry {
    uint64_t seed;
    double score;
    unsigned line;
  };
  // method → task → runs, and the line of each (method, task, seed): a repeat is found in one
  // lookup, not by scanning the task's earlier runs (quadratic in a long file).
  std::map<std::string, std::map<std::string, std::vector<Entry>>> raw;
  std::map<std::string, std::map<std::string, std::unordered_map<uint64_t, unsigned>>> seen;
  try {
    io::CSVReader<4, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>> in(path.c_str(), text.data(),
                                                                                    text.data() + text.size());
    in.read_header(io::ignore_extra_column, "method", "task", "seed", "score");
    std::string method, task, seed_text, score_text;
    while (in.read_row(method, task, seed_text, score_text)) {
      const unsigned line = in.get_file_line() + header_lines;
      DSP_DEMAND(!method.empty(), path << ":" << line << ": empty method");
      DSP_DEMAND(!task.empty(), path << ":" << line << ": empty task");
      // Names become JSON keys (--json), which must be UTF-8.
      DSP_DEMAND(text::is_utf8(method), path << ":" << line << ": method '" << text::printable(method) << "' is not valid UTF-8");
      DSP_DEMAND(text::is_utf8(task), path << ":" << line << ": task '" << text::printable(task) << "' is not valid UTF-8");
      uint64_t seed = 0;
      DSP_DEMAND(parse_seed(seed_text, seed), path << ":" << line << ": seed '" << seed_text << "' is not a non-negative integer");
      double score = 0;
      DSP_DEMAND(parse_double(score_text, score), path << ":" << line << ": score '" << score_text << "' is not a number");
      DSP_DEMAND(std::isfinite(score), path << ":" << line << ": score '" << score_text << "' is not finite");
      const auto [earlier, first] = seen[method][task].emplace(seed, line);
      const unsigned earlier_line = earlier->second;
      DSP_DEMAND(first, path << ":" << line << ": method '" << method << "', task '" << task << "', seed " << seed
                             << " repeats line " << earlier_line);
      raw[method][task].push_back({seed, score, line});
    }
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read scores '" << path << "': " << e.what());
  }
  DSP_DEMAND(!raw.empty(), "cannot read scores '" << path << "': no score rows after the header");
  std::map<std::string, MethodScores> out;
  for (auto& [method, tasks] : raw) {
    const auto& [first_task, first_runs] = *tasks.begin();
    MethodScores m;
    std::vector<std::vector<double>> columns;
    for (auto& [task, runs] : tasks) {
      DSP_DEMAND(runs.size() == first_runs.size(),
                 path << ":" << runs.front().line << ": method '" << method << "' has " << runs.size()
                      << " run(s) on task '" << task << "' (first row at this line) but " << first_runs.size()
                      << " on task '" << first_task << "' (first row at line " << first_runs.front().line
                      << "); the stratified bootstrap needs the same number of runs on every task");
      std::sort(runs.begin(), runs.end(), [](const Entry& a, const Entry& b) { return a.seed < b.seed; });
      std::vector<double> column;
      for (const auto& e : runs) column.push_back(e.score);
      columns.push_back(std::move(column));
      m.tasks.push_back(task);
    }
    m.scores = ScoreMatrix::from_task_columns(columns, m.tasks);
    out[method] = std::move(m);
  }
  return out;
}

std::vector<MethodSummary> summarise_scores(const std::map<std::string, MethodScores>& scores, uint64_t seed,
                                            std::size_t reps, double confidence) {
  std::vector<MethodSummary> out;
  const Rng root(seed);
  for (const auto& [method, m] : scores) {
    Rng rng = root.child(method);
    MethodSummary s;
    s.method = method;
    s.iqm = bootstrap_ci(m.scores, [](const ScoreMatrix& x) { return iqm(x); }, rng, reps, confidence);
    s.n_runs = static_cast<int>(m.scores.runs());
    s.n_tasks = static_cast<int>(m.scores.tasks());
    out.push_back(s);
  }
  return out;
}

std::string summary_text(const std::vector<MethodSummary>& summary) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %8s %8s %8s %6s %7s\n", "method", "iqm", "ci_low", "ci_high", "n_runs",
                "n_tasks");
  out << line;
  for (const auto& s : summary) {
    std::snprintf(line, sizeof line, "%-20s %8.4f %8.4f %8.4f %6d %7d\n", s.method.c_str(), s.iqm.point, s.iqm.low,
                  s.iqm.high, s.n_runs, s.n_tasks);
    out << line;
  }
  return out.str();
}

std::string summary_json(const std::vector<MethodSummary>& summary) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& s : summary)
    j[s.method] = {{"iqm", s.iqm.point}, {"ci_low", s.iqm.low}, {"ci_high", s.iqm.high},
                   {"n_runs", s.n_runs}, {"n_tasks", s.n_tasks}};
  return j.dump(2) + "\n";
}

}  // namespace dspbench::report
