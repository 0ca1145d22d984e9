#include "benchmark/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"

namespace dspbench {

namespace {
constexpr const char* kDoneMarker = "# done\n";

std::string cell_label(const CellConfig& c) {
  std::string label;
  for (const auto& [k, v] : c.identity()) label += (label.empty() ? "" : " ") + k + "=" + v;
  return label;
}

// A cached cell is a CSV (header + one row) ending in the done marker, written atomically.
bool read_cached_row(const std::string& path, std::string& header, std::string& row) {
  if (!file_exists(path)) return false;
  const std::string text = read_file(path);
  if (text.size() < std::char_traits<char>::length(kDoneMarker) ||
      text.compare(text.size() - std::char_traits<char>::length(kDoneMarker), std::string::npos, kDoneMarker) != 0)
    return false;
  const size_t first = text.find('\n');
  const size_t second = text.find('\n', first + 1);
  if (first == std::string::npos || second == std::string::npos) return false;
  header = text.substr(0, first);
  row = text.substr(first + 1, second - first - 1);
  return !row.empty();
}
}  // namespace

std::vector<CellConfig> paper_grid(const Profile& profile) {
  std::vector<CellConfig> cells;
  const auto table = report::needle_reach_table();
  for (const auto& cell : table.cells) {
    for (uint64_t seed : profile.seeds) {
      CellConfig c;
      c.task = cell.task;
      c.method = cell.method;
      c.clean = cell.clean;
      c.perturbed = cell.perturbed;
      c.noise = cell.noise;
      c.seed = seed;
      cells.push_back(c);
    }
  }
  return cells;
}

SweepSummary run_sweep(const std::vector<CellConfig>& cells, const Profile& profile, const SweepOptions& options) {
  for (const auto& c : cells) c.validate();
  SweepSummary summary;
  summary.total = static_cast<int>(cells.size());
  if (options.dry_run) return summary;
  const std::string cell_dir = options.results_dir + "/cells";
  make_directories(cell_dir);

  std::vector<std::string> keys;
  std::vector<int> todo;
  for (size_t i = 0; i < cells.size(); ++i) {
    keys.push_back(cell_key(cells[i], profile));
    std::string header, row;
    if (read_cached_row(cell_dir + "/" + keys.back() + ".csv", header, row)) ++summary.cached;
    else todo.push_back(static_cast<int>(i));
  }

  std::mutex lock;
  std::atomic<int> done{0};
  const auto started = std::chrono::steady_clock::now();
  parallel_for(static_cast<int>(todo.size()), options.jobs, [&](int k) {
    const CellConfig& cell = cells[todo[k]];
    const std::string path = cell_dir + "/" + keys[todo[k]] + ".csv";
    try {
      CellRun run = run_cell(cell, profile, 1);
      if (!run.filter_log.empty()) write_file_atomically(cell_dir + "/" + keys[todo[k]] + ".filter.csv", filter_log_csv(run.filter_log));
      write_file_atomically(path, to_csv({run.row}) + kDoneMarker);
      std::lock_guard<std::mutex> guard(lock);
      ++summary.computed;
      if (run.row.get("status") != "ok") summary.failures.push_back(cell_label(cell) + ": " + run.row.get("failure"));
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> guard(lock);
      summary.failures.push_back(cell_label(cell) + ": " + e.what());
    }
    const int finished = ++done;
    if (!options.quiet) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double eta = elapsed / finished * (static_cast<double>(todo.size()) - finished);
      std::lock_guard<std::mutex> guard(lock);
      std::fprintf(stderr, "[%d/%zu] elapsed %.0fs, ETA %.0fs, last: %s\n", finished + summary.cached, cells.size(),
                   elapsed, eta, cell_label(cell).c_str());
    }
  });
  summary.failed = static_cast<int>(summary.failures.size());

  // results.csv: every finished cell in this directory (also other shards'), sorted by key.
  std::vector<std::pair<std::string, std::string>> rows;
  std::string header;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(cell_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 5 || name.find(".filter.") != std::string::npos || entry.path().extension() != ".csv") continue;
    std::string h, row;
    if (!read_cached_row(entry.path().string(), h, row)) continue;
    if (header.empty()) header = h;
    if (h != header) continue;  // rows of another result format version are not mixed in
    rows.emplace_back(entry.path().stem().string(), row);
  }
  std::sort(rows.begin(), rows.end());
  if (!rows.empty()) {
    std::string text = header + "\n";
    for (const auto& [key, row] : rows) text += row + "\n";
    write_file_atomically(options.results_dir + "/results.csv", text);
  }
  return summary;
}

std::vector<std::string> write_tables(const std::string& results_dir, const std::string& profile_name) {
  const auto results = report::read_results(results_dir + "/results.csv");
  const std::string reported_path = std::string(build_info::kSourceDir) + "/../shared/paper/reported.csv";
  std::map<std::string, report::PaperValue> reported;
  if (file_exists(reported_path))
    reported = report::read_reported(reported_path);
  else
    std::fprintf(stderr, "dspbench: warning: %s not found; tables show no paper numbers\n", reported_path.c_str());
  const std::string table_dir = results_dir + "/tables";
  make_directories(table_dir);
  std::vector<std::string> written;
  for (const auto& spec : {report::needle_reach_table()}) {
    const auto cells = report::aggregate_table(spec, results, reported, /*seed=*/derive_seed(0, spec.name));
    write_file_atomically(table_dir + "/" + spec.name + ".csv", report::table_csv(cells));
    write_file_atomically(table_dir + "/" + spec.name + ".tex", report::table_latex(spec, cells, profile_name));
    written.push_back(table_dir + "/" + spec.name + ".csv");
    written.push_back(table_dir + "/" + spec.name + ".tex");
  }
  return written;
}

}  // namespace dspbench
