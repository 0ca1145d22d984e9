// dspbench: one executable, one subcommand per step of the pipeline.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "benchmark/cell.hpp"
#include "benchmark/sweep.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/provenance.hpp"
#include "data/action_noise.hpp"
#include "data/demonstrations.hpp"
#include "dsp/thresholds/error_list.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "envs/env.hpp"

using namespace dspbench;

namespace {

int run_tasks(bool json) {
  nlohmann::json all = nlohmann::json::array();
  if (!json) std::printf("%-14s %-7s %4s %5s %4s %8s  %s\n", "task", "arm", "obs", "goal", "act", "horizon", "trajectory perturbations");
  for (const auto& entry : task_registry()) {
    const TaskSpec& s = task_spec(entry.name);
    std::string perturbations;
    nlohmann::json plist = nlohmann::json::array();
    for (const auto& p : s.perturbations) {
      perturbations += (perturbations.empty() ? "" : ", ") + std::to_string(p.number) + " " + p.name;
      plist.push_back({{"number", p.number}, {"name", p.name}, {"description", p.description}});
    }
    if (json)
      all.push_back({{"task", s.name}, {"arm", s.arm}, {"obs_dim", s.obs_dim}, {"goal_dim", s.goal_dim},
                     {"act_dim", s.act_dim}, {"horizon", s.horizon}, {"perturbations", plist}});
    else
      std::printf("%-14s %-7s %4d %5d %4d %8d  %s\n", s.name.c_str(), s.arm.c_str(), s.obs_dim, s.goal_dim, s.act_dim,
                  s.horizon, perturbations.empty() ? "-" : perturbations.c_str());
  }
  if (json) std::cout << all.dump(2) << "\n";
  return 0;
}

// "--perturb 2" or "--perturb didnt_grasp" → the task's perturbation number (0 = clean).
int resolve_perturbation(const TaskSpec& spec, const std::string& perturb) {
  if (perturb.empty() || perturb == "none" || perturb == "0") return 0;
  std::vector<std::string> known;
  for (const auto& p : spec.perturbations) {
    if (p.name == perturb || std::to_string(p.number) == perturb) return p.number;
    known.push_back(std::to_string(p.number) + "/" + p.name);
  }
  DSP_DEMAND(false, unknown_name_message("perturbation of " + spec.name, perturb, known));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dspbench: reproducibility suite for the Diffusion Stabilizer Policy paper"};
  app.require_subcommand(1);

  bool json = false;
  auto* tasks = app.add_subcommand("tasks", "List every registered task");
  tasks->add_flag("--json", json, "Print JSON instead of a table");

  std::string task, perturb;
  int episodes = 100;
  uint64_t seed = 1;
  int threads = 1;
  auto* expert = app.add_subcommand("expert", "Roll out the scripted expert and print its success rate");
  expert->add_option("--task", task, "Task name (see `dspbench tasks`)")->required();
  expert->add_option("--episodes", episodes, "Number of episodes")->capture_default_str();
  expert->add_option("--seed", seed, "Seed of the scene stream")->capture_default_str();
  expert->add_option("--perturb", perturb, "Trajectory perturbation: its number or name (default: clean expert)");
  expert->add_option("--threads", threads, "Episodes simulated at once")->capture_default_str();
  expert->add_flag("--json", json, "Print one JSON object");

  CellConfig cell;
  std::string profile_name = "quick";
  std::string out_path;
  auto* train = app.add_subcommand("train", "Generate data, train one method, evaluate, write one result row");
  train->add_option("--task", cell.task, "Task name")->required();
  train->add_option("--method", cell.method, "bc, dp or dsp")->required();
  train->add_option("--clean", cell.clean, "Clean episodes N")->required();
  train->add_option("--perturbed", cell.perturbed, "Perturbed episodes Ñ")->capture_default_str();
  train->add_option("--noise", cell.noise, "gaussian, uniform, poisson, type1, type2 or type3")->capture_default_str();
  train->add_option("--threshold", cell.threshold, "DSP threshold (mean, strict, loose, otsu, gmm, kmeans)")->capture_default_str();
  train->add_option("--mode", cell.mode, "DSP filtering mode: online or offline")->capture_default_str();
  train->add_option("--filter-clean", cell.filter_clean, "Score and drop clean samples of a mixed batch too")->capture_default_str();
  train->add_option("--seed", cell.seed, "Seed of everything in the cell")->required();
  train->add_option("--profile", profile_name, "Profile name or .toml path")->capture_default_str();
  train->add_option("--threads", threads, "Threads for simulation (results do not depend on it)")->capture_default_str();
  train->add_option("--out", out_path, "Result CSV to write (atomically)")->required();

  std::string method_name, errors_path;
  auto* threshold = app.add_subcommand("threshold", "Compute a filter threshold over a list of errors");
  threshold->add_option("--method", method_name, "mean, strict, loose, otsu, gmm or kmeans")->required();
  threshold->add_option("--errors", errors_path, "One error per line, or a CSV with an 'error' column")->required();
  threshold->add_flag("--json", json, "Print {\"method\", \"threshold\", \"n\"}");

  std::string grid = "paper", results_dir = "results";
  int jobs = 2;
  bool dry_run = false;
  auto* sweep = app.add_subcommand("sweep", "Run the cells of a grid (cached, resumable) and write the tables");
  sweep->add_option("--grid", grid, "Grid: 'paper' (built in)")->capture_default_str();
  sweep->add_option("--profile", profile_name, "Profile name or .toml path")->capture_default_str();
  sweep->add_option("--results", results_dir, "Results directory (cache, results.csv, tables/)")->capture_default_str();
  sweep->add_option("--jobs", jobs, "Cells run at once, one core each")->capture_default_str();
  sweep->add_flag("--dry-run", dry_run, "Only print the cell count");

  auto* report = app.add_subcommand("report", "Write the tables from an existing results directory");
  report->add_option("--results", results_dir, "Results directory")->capture_default_str();
  report->add_option("--profile", profile_name, "Profile named in captions")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*tasks) return run_tasks(json);

    if (*expert) {
      const TaskSpec& spec = task_spec(task);
      const int number = resolve_perturbation(spec, perturb);
      const ExpertStats stats = evaluate_expert(task, episodes, seed, number, threads);
      std::string perturb_name = "none";
      for (const auto& p : spec.perturbations)
        if (p.number == number) perturb_name = p.name;
      if (json) {
        nlohmann::json out = {{"task", spec.name}, {"episodes", stats.episodes}, {"success_rate", stats.success_rate()},
                              {"perturb", perturb_name}, {"seed", seed}};
        std::cout << out.dump() << "\n";
      } else {
        std::printf("%s expert (%s): %d/%d successful at the final step, success rate %.3f\n", spec.name.c_str(),
                    perturb_name.c_str(), stats.successes, stats.episodes, stats.success_rate());
      }
      return 0;
    }

    if (*train) {
      DSP_DEMAND(threads > 0, "--threads must be positive, got " << threads);
      const Profile profile = load_profile(profile_name);
      cell.validate();
      const CellRun run = run_cell(cell, profile, threads);
      write_file_atomically(out_path, to_csv({run.row}));
      if (!run.filter_log.empty()) write_file_atomically(out_path + ".filter.csv", filter_log_csv(run.filter_log));
      std::printf("%s %s: success rate %s (%s) in %ss -> %s\n", cell.task.c_str(), cell.method.c_str(),
                  run.row.get("success_rate").c_str(), run.row.get("status").c_str(), run.row.get("wall_seconds").c_str(),
                  out_path.c_str());
      return run.row.get("status") == "ok" ? 0 : 3;
    }

    if (*threshold) {
      const auto& entry = thresholds::find_threshold(method_name);
      const thresholds::ErrorList errors = thresholds::read_error_list_with_lines(errors_path);
      thresholds::validate_for_threshold(errors, entry.name);
      const double value = thresholds::compute_threshold(entry.name, errors.values);
      if (json) {
        std::cout << nlohmann::json{{"method", std::string(entry.name)}, {"threshold", value}, {"n", errors.values.size()}}.dump() << "\n";
      } else {
        std::printf("%.17g\n", value);
      }
      return 0;
    }

    if (*sweep) {
      DSP_DEMAND(grid == "paper", "unknown grid '" << grid << "' (known: paper)");
      DSP_DEMAND(jobs > 0, "--jobs must be positive, got " << jobs);
      const Profile profile = load_profile(profile_name);
      const auto cells = paper_grid(profile);
      SweepOptions options;
      options.results_dir = results_dir;
      options.jobs = jobs;
      options.dry_run = dry_run;
      const SweepSummary summary = run_sweep(cells, profile, options);
      if (dry_run) {
        std::printf("%d cells in grid '%s' on profile '%s'\n", summary.total, grid.c_str(), profile.name.c_str());
        return 0;
      }
      std::printf("%d cells: %d cached, %d computed, %d failed\n", summary.total, summary.cached, summary.computed,
                  summary.failed);
      for (const auto& f : summary.failures) std::printf("  failed: %s\n", f.c_str());
      for (const auto& path : write_tables(results_dir, profile.name)) std::printf("table: %s\n", path.c_str());
      std::printf("results: %s/results.csv\n", results_dir.c_str());
      return summary.failed ? 4 : 0;
    }

    if (*report) {
      for (const auto& path : write_tables(results_dir, profile_name)) std::printf("table: %s\n", path.c_str());
      return 0;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "dspbench: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
