// Subcommands of the dspbench executable. Each lives in its own benchmark/cli_*.cpp and adds
// itself to the app; a new subcommand is one file plus one line in main.cpp's list.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>

namespace dspbench::cli {

struct Subcommand {
  CLI::App* app = nullptr;
  // Runs after parsing when this subcommand was chosen; returns the exit code. Any exception
  // (dspbench::Error or a standard one) is printed by main and exits with status 2.
  std::function<int()> run;
};

Subcommand add_tasks(CLI::App& app);
Subcommand add_methods(CLI::App& app);  // benchmark/cli_methods.cpp
Subcommand add_expert(CLI::App& app);
Subcommand add_train(CLI::App& app);
Subcommand add_threshold(CLI::App& app);
Subcommand add_sweep(CLI::App& app);
Subcommand add_report(CLI::App& app);
Subcommand add_stats(CLI::App& app);    // benchmark/cli_stats.cpp
Subcommand add_compare(CLI::App& app);  // benchmark/cli_stats.cpp
Subcommand add_page(CLI::App& app);     // benchmark/cli_stats.cpp
Subcommand add_ab(CLI::App& app);       // benchmark/cli_ab.cpp

}  // namespace dspbench::cli
