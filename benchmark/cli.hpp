// Subcommands of the dspbench executable. Each lives in its own benchmark/cli_*.cpp and adds
// itself to the app; a new subcommand is one file plus one line in main.cpp's list.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dspbench::cli {

struct Subcommand {
  CLI::App* app = nullptr;
  // Runs after parsing when this subcommand was chosen; returns the exit code. Any exception
  // (dspbench::Error or a standard one) is printed by main and exits with status 2.
  std::function<int()> run;
};

// What `dspbench sweep` does, as `dspbench run` calls it too (benchmark/cli_sweep.cpp).
struct SweepRequest {
  std::string grid = "paper", profile = "quick", results = "results", shard = "1/1";
  std::vector<std::string> only;  // artefacts; empty: all
  int jobs = 2;
  bool dry_run = false, collect = false, quiet = false, retry_failed = false, no_paper = false;
  // Called once the results directory is locked, before any cell runs (not on --dry-run).
  std::function<void()> before_cells;
};
// Returns the exit code of `dspbench sweep`.
int sweep(const SweepRequest& request);

Subcommand add_tasks(CLI::App& app);
Subcommand add_methods(CLI::App& app);  // benchmark/cli_methods.cpp
Subcommand add_expert(CLI::App& app);
Subcommand add_train(CLI::App& app);
Subcommand add_threshold(CLI::App& app);
Subcommand add_sweep(CLI::App& app);
Subcommand add_report(CLI::App& app);
Subcommand add_run(CLI::App& app);      // benchmark/cli_run.cpp
Subcommand add_stats(CLI::App& app);    // benchmark/cli_stats.cpp
Subcommand add_compare(CLI::App& app);  // benchmark/cli_stats.cpp
Subcommand add_page(CLI::App& app);     // benchmark/cli_stats.cpp
Subcommand add_ab(CLI::App& app);       // benchmark/cli_ab.cpp

}  // namespace dspbench::cli
