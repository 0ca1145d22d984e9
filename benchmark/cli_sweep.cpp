// dspbench sweep, dspbench report: the grid, its cache, and the tables.
#include <cstdio>
#include <memory>

#include "benchmark/cli.hpp"
#include "benchmark/sweep.hpp"
#include "core/error.hpp"
#include "core/profile.hpp"

namespace dspbench::cli {

Subcommand add_sweep(CLI::App& app) {
  struct Args {
    std::string grid = "paper", profile = "quick", results = "results";
    int jobs = 2;
    bool dry_run = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("sweep", "Run the cells of a grid (cached, resumable) and write the tables");
  sub->add_option("--grid", a->grid, "Grid: 'paper' (built in)")->capture_default_str();
  sub->add_option("--profile", a->profile, "Profile name or .toml path")->capture_default_str();
  sub->add_option("--results", a->results, "Results directory (cache, results.csv, tables/)")->capture_default_str();
  sub->add_option("--jobs", a->jobs, "Cells run at once, one core each")->capture_default_str();
  sub->add_flag("--dry-run", a->dry_run, "Only print the cell count");
  return {sub, [a] {
            DSP_DEMAND(a->grid == "paper", "unknown grid '" << a->grid << "' (known: paper)");
            DSP_DEMAND(a->jobs > 0, "--jobs must be positive, got " << a->jobs);
            const Profile profile = load_profile(a->profile);
            const auto cells = paper_grid(profile);
            SweepOptions options;
            options.results_dir = a->results;
            options.jobs = a->jobs;
            options.dry_run = a->dry_run;
            const SweepSummary summary = run_sweep(cells, profile, options);
            if (a->dry_run) {
              std::printf("%d cells in grid '%s' on profile '%s'\n", summary.total, a->grid.c_str(),
                          profile.name.c_str());
              return 0;
            }
            std::printf("%d cells: %d cached, %d computed, %d failed\n", summary.total, summary.cached,
                        summary.computed, summary.failed);
            for (const auto& f : summary.failures) std::printf("  failed: %s\n", f.c_str());
            for (const auto& path : write_tables(a->results, profile.name)) std::printf("table: %s\n", path.c_str());
            std::printf("results: %s/results.csv\n", a->results.c_str());
            return summary.failed ? 4 : 0;
          }};
}

Subcommand add_report(CLI::App& app) {
  struct Args {
    std::string results = "results", profile = "quick";
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("report", "Write the tables from an existing results directory");
  sub->add_option("--results", a->results, "Results directory")->capture_default_str();
  sub->add_option("--profile", a->profile, "Profile named in captions")->capture_default_str();
  return {sub, [a] {
            for (const auto& path : write_tables(a->results, a->profile)) std::printf("table: %s\n", path.c_str());
            return 0;
          }};
}

}  // namespace dspbench::cli
