// dspbench sweep, dspbench report: the grid, its cache, and the tables.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "benchmark/experiment.hpp"
#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "benchmark/sweep.hpp"
#include "core/atomic_file.hpp"
#include "core/dir_lock.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "report/filter_diagnosis.hpp"
#include "report/page.hpp"

namespace dspbench::cli {

namespace {
// Per-artefact files (and the tables of those with an [artefact.table]) from results_dir/results.csv.
int write_reports(const Grid& grid, const std::string& results, const Profile& profile, const std::string& only,
                  bool quiet_missing, bool paper) {
  int total_missing = 0;
  const bool have_results = file_exists(results + "/results.csv");
  // Everything is computed (every input read and checked) before the first file is written.
  RenderedFiles tables;
  if (have_results) tables = render_tables(grid, results, profile.name, only, paper);
  struct Rendered {
    const Artefact* artefact;
    RenderedFiles files;
    int missing = 0;
  };
  std::vector<Rendered> artefacts;
  for (const auto& artefact : grid.artefacts) {
    if (!only.empty() && artefact.name != only) continue;
    Rendered r{&artefact, {}, 0};
    r.files = render_artefact(grid, artefact.name, results, profile, r.missing, paper);
    artefacts.push_back(std::move(r));
  }
  const bool page = have_results && only.empty();
  if (page) {
    const CellStore cells(results);
    const auto rows = report::read_results(results + "/results.csv", result_names());
    report::read_filter_logs(cells, rows);
    report::read_filter_diagnoses(cells, rows, report::read_method_logs(results + "/results.csv"));
  }
  for (const auto& path : write_rendered(tables)) std::printf("table: %s\n", path.c_str());
  for (const auto& r : artefacts) {
    for (const auto& path : write_rendered(r.files)) std::printf("%s: %s\n", r.artefact->kind.c_str(), path.c_str());
    if (r.missing && !quiet_missing)
      std::printf("  %s: %d runnable cells have fewer finished seeds than the profile's %zu\n", r.artefact->name.c_str(),
                  r.missing, profile.seeds.size());
    total_missing += r.missing;
  }
  // The whole report (paper tables, figures, claims, HTML page) once everything is aggregated.
  if (page) {
    report::ReportOptions options;
    options.paper = paper;
    // The page is the paper's report whatever grid ran: its tables are the paper grid's.
    const report::ReportFiles files = report::write_report(results, profile.name, report_layout(load_grid("paper")), options);
    for (const auto& note : files.notes) std::printf("report: %s\n", note.c_str());
    std::printf("report: %s (%d tables, %d figures)\n", files.page.c_str(), files.tables, files.figures);
  }
  return total_missing;
}

// One lock per results directory for every shard specification (.dspbench.lock): a full sweep
// holds it alone, shards share it. Shards share a directory only with shards of the same count N
// (the deal of cells differs between counts, so 1/2 beside 1/3 computes cells twice), and never
// with the same shard twice. --collect computes nothing and takes no lock.
std::vector<std::unique_ptr<DirectoryLock>> lock_results(const std::string& dir, int index, int count, bool collect,
                                                         const std::string& what) {
  std::vector<std::unique_ptr<DirectoryLock>> locks;
  if (collect) return locks;
  using Mode = DirectoryLock::Mode;
  if (count == 1) {
    locks.push_back(std::make_unique<DirectoryLock>(dir, ".dspbench.lock", what, Mode::exclusive));
    return locks;
  }
  locks.push_back(std::make_unique<DirectoryLock>(dir, ".dspbench.lock", what, Mode::shared));
  const std::string mine = ".dspbench.lock.shards-of-" + std::to_string(count);
  locks.push_back(std::make_unique<DirectoryLock>(dir, mine, what, Mode::shared));
  // Taken before looking, so of two sweeps with other counts starting together one sees the other.
  const std::string prefix = ".dspbench.lock.shards-of-";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name == mine) continue;
    const std::string holder = DirectoryLock::holder(dir, name);
    DSP_DEMAND(holder.empty(), "results directory '" << dir << "' is in use by " << holder << " with another shard count ("
                                                     << name.substr(prefix.size()) << ", lock " << dir << "/" << name
                                                     << "); shards of one directory must all be I/" << count
                                                     << " or all I/" << name.substr(prefix.size()));
  }
  locks.push_back(std::make_unique<DirectoryLock>(
      dir, ".dspbench.lock.shard-" + std::to_string(index) + "-of-" + std::to_string(count), what, Mode::exclusive));
  return locks;
}

// "a,b" of the artefacts.
std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

// The cells of several artefacts (plan_cells of each, merged by key, sorted by key).
std::vector<PlannedCell> plan_cells_of(const Grid& grid, const Profile& profile, const std::vector<std::string>& only) {
  if (only.size() == 1) return plan_cells(grid, profile, only.front());
  std::map<std::string, PlannedCell> by_key;
  for (const auto& artefact : only)
    for (auto& cell : plan_cells(grid, profile, artefact)) {
      auto [it, inserted] = by_key.try_emplace(cell.key, cell);
      if (inserted) continue;
      for (const auto& name : cell.artefacts)
        if (std::find(it->second.artefacts.begin(), it->second.artefacts.end(), name) == it->second.artefacts.end())
          it->second.artefacts.push_back(name);
    }
  std::vector<PlannedCell> out;
  for (auto& [key, cell] : by_key) out.push_back(std::move(cell));
  return out;
}

}  // namespace

int sweep(const SweepRequest& request) {
  const SweepRequest* a = &request;
  const std::string only_text = joined(a->only);
  const auto [shard_index, shard_count] = parse_shard(a->shard);
  const Grid grid = load_grid(a->grid);
  const Profile profile = load_profile(a->profile);
  const auto all = plan_cells(grid, profile);
  const auto selected = a->only.empty() ? all : plan_cells_of(grid, profile, a->only);
  const auto mine = shard_cells(selected, profile, shard_index, shard_count);
  if (a->dry_run) {
    std::printf("%s", dry_run_report(grid, mine, profile, only_text, shard_index, shard_count).c_str());
    double peak = 0;
    for (const auto& c : mine) peak = std::max(peak, estimated_peak_bytes(c.config, profile));
    std::printf("peak memory: about %.1f GB per cell, %.1f GB at --jobs %d (this machine has %.1f GB)\n",
                peak / 1e9, peak * a->jobs / 1e9, a->jobs, physical_memory_bytes() / 1e9);
    return 0;
  }
  if (!a->collect) demand_profile_runs_here(profile, a->profile);
  if (!a->collect) demand_memory_for(mine, profile, a->jobs, a->profile);
  if (a->collect) {
    DSP_DEMAND(std::filesystem::is_directory(a->results),
               "--results '" << a->results << "': no such directory (nothing to collect)");
  }
  // The tables at the end compare with the paper: a missing reported.csv fails before any cell runs.
  if (!a->no_paper) report::paper_numbers(true);
  make_directories(a->results);
  // Every directory the sweep writes into, now, not after the first cells have run (a
  // read-only cells/ or report/ was found only once the cells had trained).
  demand_writable_directory(a->results);
  make_directories(a->results + "/cells");
  for (const char* sub : {"cells", "artefacts", "tables", "report", "report/tables", "report/figures"})
    if (std::filesystem::exists(a->results + "/" + sub)) demand_writable_directory(a->results + "/" + sub);
  const auto locks = lock_results(a->results, shard_index, shard_count, a->collect,
                                  "dspbench sweep --grid " + a->grid + " --profile " + profile.name + " --shard " + a->shard);
  SweepOptions options;
  options.results_dir = a->results;
  options.jobs = a->jobs;
  options.quiet = a->quiet;
  options.collect_only = a->collect;
  options.retry_failed = a->retry_failed;
  if (a->before_cells) a->before_cells();
  const SweepSummary s = run_sweep(mine, all, profile, options);
  std::printf("%d cells: %d cached, %d computed, %d failed, %d skipped", s.total, s.cached, s.computed,
              s.failed, s.skipped);
  if (s.cached_failed) std::printf(", %d cached failures", s.cached_failed);
  if (s.retried) std::printf(", %d failures retried", s.retried);
  if (s.recomputed_corrupt)
    std::printf(", %d corrupt files %s", s.recomputed_corrupt, a->collect ? "not collected" : "recomputed");
  if (s.stale_temporaries) std::printf(", %d stale temporaries removed", s.stale_temporaries);
  if (a->collect) std::printf(", %d missing", s.missing);
  std::printf("\n");
  if (s.computed > 0)
    std::printf("shared work: %d cells started from a stage 1 trained once, %d rows from another cell's run, "
                "%d demonstration sets generated for %d cells\n",
                s.shared_stage1, s.twin_rows, s.demo_sets, s.demo_cells);
  if (!s.skips.empty()) {
    std::printf("skipped (not dropped):\n");
    for (const auto& line : s.skips) std::printf("  skipped: %s\n", line.c_str());
  }
  // An old results.csv (another grid or profile) is never passed off as this one's.
  DSP_DEMAND(!a->collect || s.results_rows > 0,
             "--collect: no finished cell of grid '" << a->grid << "' with profile '" << profile.name << "' in "
                                                    << a->results << "/cells; nothing written");
  if (s.results_rows > 0) {
    if (a->only.size() <= 1) {
      write_reports(grid, a->results, profile, only_text, false, !a->no_paper);
    } else {
      for (const auto& artefact : a->only) write_reports(grid, a->results, profile, artefact, false, !a->no_paper);
    }
    std::printf("results: %s/results.csv (%d rows)\n", a->results.c_str(), s.results_rows);
  } else {
    std::printf("results: no finished cell yet; %s/results.csv and the reports not written\n", a->results.c_str());
  }
  for (const auto& f : s.failures) std::printf("  failed: %s\n", f.c_str());
  if (s.failed || s.cached_failed) return 4;
  return a->collect && s.missing ? 3 : 0;
          }

Subcommand add_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepRequest>();
  auto only = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("sweep", "Run the cells of a grid (cached, resumable, shardable) and write the tables");
  sub->add_option("--grid", a->grid, "Grid: 'paper' (grids/paper.toml, built in) or a .toml file")->capture_default_str();
  sub->add_option("--profile", a->profile, "Profile name or .toml path")->capture_default_str();
  sub->add_option("--results", a->results, "Results directory (cells/, results.csv, artefacts/, tables/); may be shared by shards")
      ->capture_default_str();
  sub->add_option("--only", *only, "Only the cells of this artefact (e.g. baselines)");
  sub->add_option("--shard", a->shard, "Run shard I of N (1-based; cells sorted by key, dealt round robin, cells that share work together)")
      ->capture_default_str();
  add_number(sub, "--jobs", a->jobs, "Cells run at once (cores beyond them go to each cell's training threads)", 1,
             kMaxThreads);
  sub->add_flag("--dry-run", a->dry_run, "Print the cell counts per artefact and the estimated CPU-hours; run nothing");
  sub->add_flag("--collect", a->collect,
                "Compute nothing: merge every finished cell in --results into results.csv and write the artefacts");
  sub->add_flag("--quiet", a->quiet, "No progress lines");
  sub->add_flag("--retry-failed", a->retry_failed,
                "Recompute cached cells whose run failed (without it they stay failed and the exit status is 4)");
  sub->add_flag("--no-paper", a->no_paper, "Tables without the paper's numbers (no paper/reported.csv needed)");
  return {sub, [a, only] {
            if (!only->empty()) a->only = {*only};
            return sweep(*a);
          }};
}

Subcommand add_report(CLI::App& app) {
  struct Args {
    std::string results = "results", profile = "quick", grid = "paper", only;
    bool no_paper = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("report", "Write the tables and figure data from an existing results directory");
  sub->add_option("--results", a->results, "Results directory")->capture_default_str();
  auto* profile_flag = sub->add_option("--profile", a->profile,
                                      "Profile the results were computed with (default: DIR/experiment.toml's, else quick)")
                           ->capture_default_str();
  auto* grid_flag = sub->add_option("--grid", a->grid, "Grid declaring the artefacts (default: DIR/experiment.toml's, else paper)")
                        ->capture_default_str();
  sub->add_option("--only", a->only,
                  "Only this artefact; exits with status 3 when one of its runnable cells has no finished result");
  sub->add_flag("--no-paper", a->no_paper, "Tables without the paper's numbers (no paper/reported.csv needed)");
  return {sub, [a, profile_flag, grid_flag] {
            // A results directory `dspbench run` made says its grid and profile; a flag still wins.
            if (has_sealed_experiment(a->results)) {
              const Experiment e = read_sealed_experiment(a->results);
              if (profile_flag->count() == 0) a->profile = e.profile;
              if (grid_flag->count() == 0) a->grid = e.grid;
            }
            const Grid grid = load_grid(a->grid);
            if (!a->only.empty()) grid.artefact(a->only);
            const Profile profile = load_profile(a->profile);
            DSP_DEMAND(std::filesystem::is_directory(a->results), "--results '" << a->results << "': no such directory");
            DSP_DEMAND(file_exists(a->results + "/results.csv"),
                       "--results '" << a->results << "' has no results.csv (run dspbench sweep first)");
            const int missing = write_reports(grid, a->results, profile, a->only, false, !a->no_paper);
            return !a->only.empty() && missing ? 3 : 0;
          }};
}

}  // namespace dspbench::cli
