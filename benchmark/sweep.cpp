#include "benchmark/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>
#include <set>
#include <sstream>

#include "benchmark/demo_cache.hpp"
#include "benchmark/grid_tables.hpp"
#include "benchmark/shared_work.hpp"
#include "core/atomic_file.hpp"
#include "core/cell_store.hpp"
#include "core/csv_fields.hpp"
#include "core/build_info.hpp"
#include "core/text.hpp"
#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/parallel.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"
#include "report/stats.hpp"

namespace dspbench {

namespace {

std::string cell_label(const CellConfig& c) {
  std::string label;
  for (const auto& [k, v] : c.identity()) label += (label.empty() ? "" : " ") + k + "=" + v;
  return label;
}

std::string hours(double seconds) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", seconds / 3600.0);
  return buffer;
}

std::string duration(double seconds) {
  char buffer[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) std::snprintf(buffer, sizeof(buffer), "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buffer, sizeof(buffer), "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buffer, sizeof(buffer), "%lds", s);
  return buffer;
}

std::string column_of(const std::string& header, const std::string& row, const std::string& name) {
  const auto names = csv_fields(header);
  const auto values = csv_fields(row);
  for (size_t i = 0; i < names.size() && i < values.size(); ++i)
    if (names[i] == name) return values[i];
  return "";
}

// The paper's aggregate row for the same column: "t|NeedlePick|c" → "t|Aggregate|c".
std::string replace_task(std::string key, const std::string& task) {
  const std::string from = "|" + task + "|";
  const size_t at = key.find(from);
  if (at != std::string::npos) key.replace(at, from.size(), "|Aggregate|");
  return key;
}

std::string fixed4(double x) { return text::fixed(x, 4); }

// <cell>.csv → <cell><suffix>: the files that belong to a cell's row (for a row file given by
// path; the sweep's own cells go through CellStore).
std::string cell_sibling(const std::string& cell_path, const std::string& suffix) {
  const std::string csv = CellStore::kRowSuffix;
  const bool ends_csv = cell_path.size() >= csv.size() && cell_path.compare(cell_path.size() - csv.size(), csv.size(), csv) == 0;
  return (ends_csv ? cell_path.substr(0, cell_path.size() - csv.size()) : cell_path) + suffix;
}

// Whether `target` is a file the suite writes in a results directory (a cell's files, results.csv,
// an artefact, a table, a figure's data, script or log, the page, the writability probe): the
// only temporaries a sweep removes there.
bool written_in_results(const std::string& target) {
  if (target == ".dspbench_probe") return true;
  const size_t dot = target.find('.');
  if (dot == std::string::npos || !text::is_plain_name(target.substr(0, dot))) return false;
  static const std::set<std::string> suffixes = {
      ".csv",  ".csv.meta.json",      ".filter.csv", ".filter.csv.meta.json", ".curve.csv", ".curve.csv.meta.json",
      ".resume", ".data.csv", ".data.csv.meta.json", ".tex", ".dat", ".gp", ".log", ".html", ".md",
      ".diagnosis.csv", ".diagnosis.csv.meta.json"};
  return suffixes.count(target.substr(dot)) > 0;
}

// Whether a cached row is the cell it is filed under: its identifying columns are the planned
// config's (a cell planted under a real key with another task or method is not).
bool row_is_cell(const std::string& header, const std::string& row, const CellConfig& config) {
  KeyValues identity = config.identity();
  identity.emplace_back("filter_clean", config.filter_clean ? "true" : "false");
  for (const auto& [name, value] : identity) {
    const std::string found = column_of(header, row, name);
    if (!found.empty() && found != value) return false;
  }
  return true;
}
}  // namespace

std::string cell_file_text(const ResultRow& row) { return file_format::seal("cell", to_csv({row}), ".csv"); }  // the older in-line form

bool read_cell_file(const std::string& path, const std::string& key, std::string& header, std::string& row) {
  if (!file_exists(path)) return false;
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error&) {
    return false;
  }
  std::string body;
  try {
    int version = 0;
    body = file_format::unseal(text, path, "cell", &version);
  } catch (const Error&) {
    // Partial, corrupt or foreign: recomputed. A newer format is not ours to overwrite.
    if (file_format::is_newer_format(text, path, "cell")) throw;
    return false;
  }
  const size_t first = body.find('\n');
  if (first == std::string::npos) return false;
  const size_t second = body.find('\n', first + 1);
  if (second == std::string::npos || second + 1 != body.size()) return false;  // one header, one row
  header = body.substr(0, first);
  row = body.substr(first + 1, second - first - 1);
  if (row.empty()) return false;
  if (column_of(header, row, "config_hash") != key) return false;
  // A cell may have been planted by anyone who can write cells/: its names reach results.csv, and
  // from there file names and scripts, so one the registries do not know makes it corrupt.
  const auto names = csv_fields(header), values = csv_fields(row);
  if (names.size() != values.size()) return false;
  const report::ResultNames known = result_names();
  for (size_t i = 0; i < names.size(); ++i)
    for (const char* column : {"task", "method", "noise", "threshold", "mode", "status", "profile"})
      if (names[i] == column && !report::result_name_problem(column, values[i], known).empty()) return false;
  // A cell is one unit with its filter log: a row that logged its filter (filter_recall is set)
  // without a readable, intact log is not finished.
  // So is a row whose profile evaluated along training (profile.eval_every) without its curve.
  auto intact = [](const std::string& file, const char* kind) {
    if (!file_exists(file)) return false;
    try {
      file_format::read_sealed(file, kind);
    } catch (const Error&) {
      return false;
    }
    return true;
  };
  if (!column_of(header, row, "filter_recall").empty() && !intact(filter_log_path(path), "filter_log")) return false;
  // And with the method's own files its row lists (method_logs: "<suffix>=<kind> ...").
  std::istringstream logs(column_of(header, row, "method_logs"));
  for (std::string log; logs >> log;) {
    const size_t eq = log.find('=');
    if (eq == std::string::npos || !intact(cell_sibling(path, log.substr(0, eq)), log.substr(eq + 1).c_str())) return false;
  }
  const std::string every = column_of(header, row, "profile.eval_every");
  if (!every.empty() && every != "0" && column_of(header, row, "status") == "ok" &&
      !intact(curve_path(path), "curve"))
    return false;
  return true;
}



std::string filter_log_path(const std::string& cell_path) { return cell_sibling(cell_path, CellStore::kFilterLogSuffix); }
std::string curve_path(const std::string& cell_path) { return cell_sibling(cell_path, CellStore::kCurveSuffix); }

static std::string cell_status(const std::string& header, const std::string& row) { return column_of(header, row, "status"); }

int write_results_csv(const std::string& results_dir, const std::vector<PlannedCell>& grid) {
  const CellStore cells(results_dir);
  std::map<std::string, const CellConfig*> by_key;  // sorted, once each
  for (const auto& c : grid) by_key.emplace(c.key, &c.config);
  std::string header, text;
  int rows = 0;
  for (const auto& [key, config] : by_key) {
    std::string h, row;
    if (!read_cell_file(cells.row_path(key), key, h, row) || !row_is_cell(h, row, *config)) continue;
    if (header.empty()) header = h;
    if (h != header) continue;  // rows of another result format are not mixed in
    text += row + "\n";
    ++rows;
  }
  if (rows) file_format::write_sealed(results_dir + "/results.csv", "results", header + "\n" + text);
  return rows;
}

SweepSummary run_sweep(const std::vector<PlannedCell>& cells, const std::vector<PlannedCell>& grid,
                       const Profile& profile, const SweepOptions& options) {
  SweepSummary summary;
  summary.total = static_cast<int>(cells.size());
  const CellStore store(options.results_dir);
  const std::string& cell_dir = store.dir();
  make_directories(cell_dir);
  // Leftovers of writers killed mid-write (kill -9, a crash); live writers' temporaries stay.
  for (const std::string& dir : {options.results_dir, cell_dir, options.results_dir + "/artefacts",
                                 options.results_dir + "/tables", options.results_dir + "/report",
                                 options.results_dir + "/report/tables", options.results_dir + "/report/figures"})
    summary.stale_temporaries += remove_stale_temporaries(dir, written_in_results);

  std::vector<PlannedCell> todo;
  for (size_t i = 0; i < cells.size(); ++i) {
    const PlannedCell& c = cells[i];
    if (!c.skip_reason.empty()) {
      ++summary.skipped;
      summary.skips.push_back(cell_label(c.config) + ": " + c.skip_reason);
      continue;
    }
    const std::string path = store.row_path(c.key);
    std::string header, row;
    if (read_cell_file(path, c.key, header, row) && row_is_cell(header, row, c.config)) {
      if (cell_status(header, row) == "ok") {
        ++summary.cached;
        continue;
      }
      // A cached failure stays a failure (exit 4) until it is rerun on request.
      if (!options.retry_failed || options.collect_only) {
        ++summary.cached_failed;
        summary.failures.push_back(cell_label(c.config) + ": cached failure (rerun with --retry-failed): " +
                                   column_of(header, row, "failure"));
        continue;
      }
      ++summary.retried;
    } else if (file_exists(path)) {
      ++summary.recomputed_corrupt;
      if (!options.quiet)
        std::fprintf(stderr, "sweep: %s (or its filter log) is partial, corrupt, missing or not this cell's row; %s\n",
                     path.c_str(), options.collect_only ? "not collected (--collect computes nothing)" : "recomputing");
    }
    if (options.collect_only) {
      ++summary.missing;
      continue;
    }
    todo.push_back(c);
  }
  const int runnable = summary.total - summary.skipped;

  // Test hooks (core/fault.hpp): cells whose label contains $DSPBENCH_SWEEP_FAIL throw;
  // DSPBENCH_SWEEP_UNSHARED runs every cell on its own (the rows are the same; tests compare).
  const std::string fail_match = test_hook("DSPBENCH_SWEEP_FAIL");
  const bool share = options.share_work && test_hook("DSPBENCH_SWEEP_UNSHARED").empty();
  std::vector<SharedJob> jobs;
  if (share) {
    jobs = plan_jobs(todo, profile);
  } else {
    for (size_t i = 0; i < todo.size(); ++i) jobs.push_back({{i}, {}});
  }
  // A cell's cost with its share of the work done once, for the ETA.
  std::vector<double> cost(todo.size());
  double todo_cost = 0;
  for (const SharedJob& job : jobs) {
    for (size_t k = 0; k < job.cells.size(); ++k) {
      const size_t i = job.cells[k];
      cost[i] = todo[i].cost_seconds - (k > 0 ? estimated_cost_parts(todo[i].config, profile).stage1 : 0.0);
    }
    for (const auto& twin : job.twins) cost[twin.second] = estimated_cost_parts(todo[twin.second].config, profile).overhead;
  }
  for (double c : cost) todo_cost += c;
  // The cells of one (task, seed) one after the other, so that each demonstration set is freed soon.
  auto order_key = [&](const SharedJob& job) {
    const CellConfig& c = todo[job.cells.front()].config;
    return std::make_tuple(c.task, c.seed, c.noise, job.cells.front());
  };
  std::sort(jobs.begin(), jobs.end(), [&](const SharedJob& a, const SharedJob& b) { return order_key(a) < order_key(b); });
  DemoCache demos(profile, options.demo_cache_bytes);
  // A twin too: its cell's run may fail. Unshared, no cell is expected and each generates its own.
  if (share)
    for (const PlannedCell& cell : todo) demos.expect(cell.config);

  std::mutex lock;
  int finished = 0;
  double finished_cost = 0;
  const auto started = std::chrono::steady_clock::now();
  auto progress = [&](const char* what, const std::string& label) {  // call with `lock` held
    if (options.quiet) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::string eta = "?";
    if (finished_cost > 0) eta = duration(elapsed / finished_cost * std::max(0.0, todo_cost - finished_cost));
    else if (todo_cost > 0) eta = "~" + duration(todo_cost / std::max(1, options.jobs));
    std::fprintf(stderr, "[%d/%d] elapsed %s, ETA %s, %s %s\n", summary.cached + summary.cached_failed + finished, runnable,
                 duration(elapsed).c_str(), eta.c_str(), what, label.c_str());
    std::fflush(stderr);
  };
  // Writes a finished run as its cell's files; "" or why the cell failed.
  auto store_run = [&](const PlannedCell& cell, const CellRun& run) -> std::string {
    DSP_DEMAND(run.row.get("config_hash") == cell.key, "cell key mismatch for " << cell_label(cell.config));
    // One unit: both temporaries are written before either is renamed, the row (with its done
    // marker) last, so a finished row implies its log and a full disk leaves neither.
    const std::string row_path = store.row_path(cell.key);
    std::vector<std::pair<std::string, std::string>> files;
    if (!run.filter_log.empty())
      file_format::add_sealed_files(files, store.filter_log_path(cell.key), "filter_log", filter_log_csv(run.filter_log));
    if (!run.curve.empty())
      file_format::add_sealed_files(files, store.curve_path(cell.key), "curve", curve_csv(run.curve));
    for (const auto& log : run.logs)
      file_format::add_sealed_files(files, store.log_path(cell.key, log.suffix), log.kind, log.body);
    file_format::add_sealed_files(files, row_path, "cell", to_csv({run.row}));
    write_files_atomically(files);
    std::remove(store.resume_path(cell.key).c_str());  // the row supersedes the cell's snapshot
    // A row the cache cannot read back would be recomputed by every rerun, which then exits 0.
    std::string written_header, written_row;
    DSP_DEMAND(read_cell_file(row_path, cell.key, written_header, written_row),
               "its cell file '" << row_path << "' was written but does not read back as the cell (a value the CSV "
                                 << "cannot hold?)");
    if (run.row.get("status") != "ok") return "diverged (kept as a result scored 0): " + run.row.get("failure");
    return "";
  };
  auto finish = [&](size_t i, const std::string& failure) {
    std::lock_guard<std::mutex> guard(lock);
    ++finished;
    finished_cost += cost[i];
    const std::string label = cell_label(todo[i].config);
    if (failure.empty()) ++summary.computed;
    else summary.failures.push_back(label + ": " + failure);
    progress(failure.empty() ? "done" : "FAILED", label);
  };
  auto injected = [&](size_t i) { return !fail_match.empty() && cell_label(todo[i].config).find(fail_match) != std::string::npos; };
  // Cores left over by --jobs go to the cells (results do not depend on it): two cells side by
  // side on one core each were measured slightly faster than one cell on two (README, Speed).
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int cell_threads = std::max(1, cores / std::max(1, options.jobs));
  parallel_for(static_cast<int>(jobs.size()), options.jobs, [&](int j) {
    const SharedJob& job = jobs[j];
    Stage1State stage1;           // the job's stage 1, once a cell of it has trained it
    std::vector<size_t> alone;    // twins whose cell's run did not give their row
    auto run_one = [&](size_t i, const std::vector<size_t>& twins, bool first_of_many) {
      const PlannedCell& cell = todo[i];
      {
        std::lock_guard<std::mutex> guard(lock);
        progress("running", cell_label(cell.config));
      }
      std::vector<size_t> given;  // twins this run gives
      std::string failure;
      try {
        DSP_DEMAND(!injected(i), "injected failure (DSPBENCH_SWEEP_FAIL)");
        CellSharing sharing;
        for (size_t t : twins) {
          if (injected(t)) continue;  // fails on its own
          given.push_back(t);
          sharing.twins.push_back(todo[t].config);
        }
        const DemoSet cell_demos = demos.demos(cell.config, cell_threads);
        sharing.demos = &cell_demos;
        sharing.stage1 = stage1.step > 0 ? &stage1 : nullptr;
        sharing.keep_stage1 = stage1.step == 0 && first_of_many ? &stage1 : nullptr;
        const std::vector<CellRun> runs = run_cells(cell.config, profile, cell_threads, store.resume_path(cell.key), sharing);
        failure = store_run(cell, runs[0]);
        {
          std::lock_guard<std::mutex> guard(lock);
          summary.shared_stage1 += runs[0].from_shared_stage1 ? 1 : 0;
          summary.twin_rows += static_cast<int>(given.size());
        }
        for (size_t k = 0; k < given.size(); ++k) {
          std::string twin_failure;
          try {
            twin_failure = store_run(todo[given[k]], runs[k + 1]);
          } catch (const std::exception& e) {
            twin_failure = e.what();
          }
          demos.done(todo[given[k]].config);
          finish(given[k], twin_failure);
        }
      } catch (const std::exception& e) {
        failure = e.what();
        given.clear();  // nothing was stored for them
      }
      demos.done(cell.config);
      for (size_t t : twins)
        if (std::find(given.begin(), given.end(), t) == given.end()) alone.push_back(t);
      finish(i, failure);
    };
    for (size_t k = 0; k < job.cells.size(); ++k) {
      std::vector<size_t> twins;
      for (const auto& [runs, gives] : job.twins)
        if (runs == job.cells[k]) twins.push_back(gives);
      run_one(job.cells[k], twins, job.cells.size() > 1);
    }
    for (size_t t : alone) run_one(t, {}, false);
  });
  const DemoCache::Counts made = demos.counts();
  summary.demo_sets = made.generated + made.own;
  summary.demo_cells = made.served + made.own;
  summary.failed = static_cast<int>(summary.failures.size()) - summary.cached_failed;
  std::sort(summary.failures.begin(), summary.failures.end());
  summary.results_rows = write_results_csv(options.results_dir, grid);
  return summary;
}

std::string dry_run_report(const Grid& grid, const std::vector<PlannedCell>& cells, const Profile& profile,
                           const std::string& only, int shard_index, int shard_count) {
  struct Count {
    int runnable = 0, skipped = 0;
    double seconds = 0, skipped_seconds = 0;
    std::vector<PlannedCell> cells;  // the runnable ones, for the shared work
  };
  std::map<std::string, Count> per;
  Count total;
  std::map<std::string, int> reasons;
  for (const auto& c : cells) {
    const bool skip = !c.skip_reason.empty();
    for (const auto& a : c.artefacts) {
      Count& n = per[a];
      (skip ? n.skipped : n.runnable)++;
      (skip ? n.skipped_seconds : n.seconds) += c.cost_seconds;
      if (!skip) n.cells.push_back(c);
    }
    (skip ? total.skipped : total.runnable)++;
    (skip ? total.skipped_seconds : total.seconds) += c.cost_seconds;
    if (!skip) total.cells.push_back(c);
    if (skip) reasons[c.skip_reason]++;
  }
  std::ostringstream out;
  out << "grid " << grid.source << ", profile '" << profile.name << "' (" << profile.seeds.size() << " seeds)";
  if (!only.empty()) out << ", only " << only;
  if (shard_count > 1) out << ", shard " << shard_index << "/" << shard_count;
  out << "\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%-16s %9s %9s %11s %14s %13s\n", "artefact", "runnable", "skipped", "CPU-hours",
                "+skipped CPU-h", "shared CPU-h");
  out << line;
  for (const auto& a : grid.artefacts) {
    if (!per.count(a.name)) continue;
    const Count& n = per[a.name];
    std::snprintf(line, sizeof(line), "%-16s %9d %9d %11s %14s %13s\n", a.name.c_str(), n.runnable, n.skipped,
                  hours(n.seconds).c_str(), hours(n.skipped_seconds).c_str(),
                  hours(shared_cost(n.cells, profile).seconds()).c_str());
    out << line;
  }
  const SharedCost shared = shared_cost(total.cells, profile);
  std::snprintf(line, sizeof(line), "%-16s %9d %9d %11s %14s %13s\n", "total (unique)", total.runnable, total.skipped,
                hours(total.seconds).c_str(), hours(total.skipped_seconds).c_str(), hours(shared.seconds()).c_str());
  out << line;
  out << total.runnable + total.skipped << " cells (cell x seed, each shared cell counted once): " << total.runnable
      << " runnable, " << total.skipped << " skipped; estimated " << hours(total.seconds)
      << " CPU-hours for the runnable cells, " << hours(total.seconds + total.skipped_seconds)
      << " with every declared task\n";
  // What `dspbench sweep` does once for several cells (benchmark/shared_work.hpp); each row is the same.
  out << "shared work counted once (\"shared CPU-h\"; an artefact's alone, the total's over all its cells): "
      << hours(shared.seconds()) << " CPU-hours, " << hours(shared.cells_seconds - shared.seconds()) << " fewer:\n"
      << "  DSP stage 1 trained once per group of cells that differ only in threshold, mode or oracle filter: "
      << shared.stage1_groups << " groups, " << shared.stage1_saved << " stage 1s fewer, -" << hours(shared.stage1_seconds)
      << "\n"
      << "  dp(N, 0) rows from the run of dsp(N, 0) (its two stages add up to dp's steps): " << shared.twins
      << " runs fewer, -" << hours(shared.twin_seconds) << "\n"
      << "  demonstrations generated once per (task, seed) and (task, noise, seed): " << shared.demo_sets
      << " sets instead of " << shared.demo_cells << " generations, -" << hours(shared.demo_seconds) << "\n";
  for (const auto& [reason, n] : reasons) out << "  skipped " << n << ": " << reason << "\n";
  return out.str();
}

std::vector<std::string> write_artefact(const Grid& grid, const std::string& name, const std::string& results_dir,
                                        const Profile& profile, int& missing, bool compare_paper) {
  return write_rendered(render_artefact(grid, name, results_dir, profile, missing, compare_paper));
}

std::vector<std::string> write_rendered(const RenderedFiles& files) {
  std::vector<std::string> written;
  for (const auto& [path, text] : files) {
    make_directories(directory_of(path));
    write_file_atomically(path, text);
    const std::string sidecar = ".meta.json";
    const bool is_sidecar = path.size() > sidecar.size() && path.compare(path.size() - sidecar.size(), sidecar.size(), sidecar) == 0;
    if (!is_sidecar) written.push_back(path);
  }
  return written;
}

RenderedFiles render_artefact(const Grid& grid, const std::string& name, const std::string& results_dir,
                              const Profile& profile, int& missing, bool compare_paper) {
  const Artefact& artefact = grid.artefact(name);
  missing = 0;
  std::vector<report::ResultRecord> results;
  if (file_exists(results_dir + "/results.csv")) results = report::read_results(results_dir + "/results.csv", result_names());
  const auto reported = report::paper_numbers(compare_paper);

  // A row names the noise as the grid declares it, so "trajectory" cells of different types per
  // task share one setting (and one aggregate).
  auto setting_of = [](const GridCell& g) {
    const CellConfig& c = g.config;
    return "(" + std::to_string(c.clean) + "," + std::to_string(c.perturbed) + ") " +
           (c.perturbed ? (g.declared_noise.empty() ? c.noise : g.declared_noise) : "clean");
  };
  auto table_cell = [&](const GridCell& g) {
    const CellConfig& c = g.config;
    const KeyValues id = c.identity();
    report::TableCell t;
    t.setting = setting_of(g);
    t.filter_clean = c.filter_clean;
    t.method_label = g.label;
    t.task = c.task;
    t.method = c.method;
    t.noise = id[4].second;
    t.threshold = id[5].second;
    t.mode = id[6].second;
    t.clean = c.clean;
    t.perturbed = c.perturbed;
    t.paper_key = g.paper_key;
    return t;
  };
  // One row per declared cell, then per (setting, label) an aggregate over its tasks: all
  // through report::aggregate_table, so these numbers are the paper tables' numbers.
  report::TableSpec spec;
  spec.name = artefact.name;
  std::vector<const GridCell*> row_cells;
  std::vector<std::pair<std::string, std::string>> group_order;
  std::map<std::pair<std::string, std::string>, report::TableCell> groups;
  std::map<std::pair<std::string, std::string>, std::set<std::string>> group_keys;
  for (const auto& cell : artefact.cells) {
    spec.cells.push_back(table_cell(cell));
    row_cells.push_back(&cell);
    const auto group = std::make_pair(setting_of(cell), cell.label);
    if (!groups.count(group)) {
      group_order.push_back(group);
      groups[group] = spec.cells.back();
      groups[group].task.clear();
    }
    groups[group].tasks.push_back(cell.config.task);
    if (cell.config.noise != groups[group].noise) groups[group].task_noise[cell.config.task] = cell.config.noise;
    group_keys[group].insert(replace_task(cell.paper_key, cell.config.task));
  }
  for (const auto& group : group_order) {
    report::TableCell t = groups[group];
    if (t.tasks.size() < 2) continue;
    const auto& keys = group_keys[group];
    t.paper_key = keys.size() == 1 ? *keys.begin() : "";
    spec.cells.push_back(t);
  }
  const auto cells = report::aggregate_table(spec, results, reported, /*seed=*/0);

  std::ostringstream out;
  out << "artefact,setting,method,task,clean,perturbed,noise,threshold,mode,status,n_runs,n_failed,iqm,ci_low,ci_high,"
         "paper,paper_ci,paper_key,stage2_kept_fraction,stage2_perturbed_kept_fraction,stage2_threshold,mark\n";
  auto number = [](double x) { return std::isfinite(x) ? fixed4(x) : std::string(); };
  for (size_t i = 0; i < cells.size(); ++i) {
    const report::AggregatedCell& a = cells[i];
    const bool aggregate = i >= row_cells.size();
    std::string status = a.runs > 0 ? "ok" : "missing";
    if (!aggregate) {
      const GridCell& g = *row_cells[i];
      if (!g.skip_reason.empty()) status = "skipped: " + g.skip_reason;
      else if (a.runs < static_cast<int>(profile.seeds.size())) ++missing;
    } else if (a.runs == 0) {
      continue;  // no task of the group has runs yet
    }
    const report::TableCell& t = a.cell;
    const std::string stats = a.runs > 0 ? fixed4(a.iqm) + "," + fixed4(a.ci_low) + "," + fixed4(a.ci_high) : ",,";
    const std::string paper = a.has_paper ? fixed4(a.paper) + "," + a.paper_ci : ",";
    out << artefact.name << ",\"" << t.setting << "\"," << csv_escape(t.method_label) << ","
        << (aggregate ? "Aggregate" : t.task) << "," << (aggregate ? "" : std::to_string(t.clean)) << ","
        << (aggregate ? "" : std::to_string(t.perturbed)) << "," << (aggregate ? "" : t.noise) << ","
        << (aggregate ? "" : t.threshold) << "," << (aggregate ? "" : t.mode) << "," << csv_escape(status) << ","
        << a.runs * std::max(a.n_tasks, 1) << "," << a.failed << "," << stats << "," << paper << ","
        << csv_escape(a.has_paper ? t.paper_key : (aggregate ? "" : t.paper_key)) << "," << number(a.stage2_kept) << ","
        << number(a.stage2_perturbed_kept) << "," << (std::isfinite(a.stage2_threshold) ? std::to_string(a.stage2_threshold) : "")
        << "," << csv_escape(a.mark) << "\n";
  }
  const std::string dir = results_dir + "/artefacts";
  RenderedFiles rendered;
  file_format::add_sealed_files(rendered, dir + "/" + artefact.name + ".csv", "artefact", out.str());

  // A figure's data: the filter log of every finished DSP cell × seed, long format. A finished
  // row whose log is gone is an error, not a row silently left out of the figure.
  if (artefact.kind == "figure") {
    std::set<std::string> logged;
    for (const auto& r : results)
      if (method_filters(r.method) && r.status == "ok") logged.insert(r.config_hash);
    std::ostringstream data;
    data << "task,noise,threshold,mode,seed,step,seen,perturbed_seen,dropped,perturbed_dropped,recall,accuracy,"
            "precision,kept_fraction,threshold_value,clean_set_scored\n";
    const CellStore store(results_dir);
    for (const auto& cell : artefact.cells) {
      if (!method_filters(cell.config.method) || !cell.skip_reason.empty()) continue;
      for (uint64_t seed : profile.seeds) {
        CellConfig c = cell.config;
        c.seed = seed;
        const std::string key = cell_key(c, profile);
        const std::string path = store.filter_log_path(key);
        if (!file_exists(path)) {
          DSP_DEMAND(!logged.count(key), "filter log '" << path << "' of a finished result in " << results_dir
                                                        << "/results.csv is missing; rerun dspbench sweep to recompute the cell");
          continue;
        }
        std::istringstream in(file_format::read_sealed(path, "filter_log"));
        std::string line;
        std::getline(in, line);  // header
        while (std::getline(in, line))
          data << c.task << "," << c.noise << "," << c.threshold << "," << c.mode << "," << seed << "," << line << "\n";
      }
    }
    const std::string path = dir + "/" + artefact.name + ".data.csv";
    file_format::add_sealed_files(rendered, path, "artefact", data.str());
  }
  return rendered;
}

std::vector<std::string> write_tables(const Grid& grid, const std::string& results_dir, const std::string& profile_name,
                                      const std::string& only, bool compare_paper) {
  return write_rendered(render_tables(grid, results_dir, profile_name, only, compare_paper));
}

RenderedFiles render_tables(const Grid& grid, const std::string& results_dir, const std::string& profile_name,
                            const std::string& only, bool compare_paper) {
  const auto results = report::read_results(results_dir + "/results.csv", result_names());
  const auto reported = report::paper_numbers(compare_paper);
  const std::string table_dir = results_dir + "/tables";
  RenderedFiles rendered;
  for (const auto& artefact : grid.artefacts) {
    if (!artefact.table || (!only.empty() && artefact.name != only)) continue;
    const report::TableSpec spec = table_spec(artefact, grid.categories);
    const auto cells = report::aggregate_table(spec, results, reported, /*seed=*/0);
    report::TableContext context;  // the sweep's captions name the profile only
    context.profile = profile_name;
    for (auto& file : report::table_files(spec, cells, context, table_dir)) rendered.push_back(std::move(file));
  }
  return rendered;
}

}  // namespace dspbench
