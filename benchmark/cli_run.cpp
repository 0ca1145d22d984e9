// dspbench run EXPERIMENT: the sweep an experiment file names (benchmark/experiment.hpp), its
// resolved experiment sealed into the results directory first.
#include <cstdio>
#include <memory>
#include <string>

#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "benchmark/experiment.hpp"
#include "core/error.hpp"

namespace dspbench::cli {

Subcommand add_run(CLI::App& app) {
  struct Args {
    std::string experiment, results;
    int jobs = 0;
    bool dry_run = false, quiet = false, retry_failed = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "run", "Run an experiment (experiments/<name>.toml: grid, profile, results directory): its sweep, then its page");
  sub->add_option("experiment", a->experiment, "Experiment: a name (experiments/<name>.toml, shipped) or a .toml file")
      ->required();
  sub->add_option("--results", a->results, "Results directory (default: the experiment's 'results')");
  add_number(sub, "--jobs", a->jobs, "Cells run at once (default: the experiment's 'jobs')", 1, kMaxThreads);
  sub->add_flag("--dry-run", a->dry_run, "Print the cell counts per artefact and the estimated CPU-hours; run nothing");
  sub->add_flag("--quiet", a->quiet, "No progress lines");
  sub->add_flag("--retry-failed", a->retry_failed, "Recompute cached cells whose run failed");
  return {sub, [a] {
            Experiment e = resolve_experiment(load_experiment(a->experiment));
            if (!a->results.empty()) e.results = a->results;
            if (a->jobs > 0) e.jobs = a->jobs;
            check_experiment(e);
            std::printf("experiment %s (%s): grid %s, profile %s, results %s\n", e.name.c_str(), e.source.c_str(),
                        e.grid.c_str(), e.profile.c_str(), e.results.c_str());
            SweepRequest request;
            request.grid = e.grid;
            request.profile = e.profile;
            request.results = e.results;
            request.only = e.only;
            request.jobs = e.jobs;
            request.no_paper = e.no_paper;
            request.dry_run = a->dry_run;
            request.quiet = a->quiet;
            request.retry_failed = a->retry_failed;
            // Sealed once the directory is locked and before any cell runs: a results directory
            // says what made it, and one made by another experiment is refused.
            request.before_cells = [e] {
              seal_experiment(e.results, e);
              std::printf("experiment: %s\n", sealed_experiment_path(e.results).c_str());
            };
            return sweep(request);
          }};
}

}  // namespace dspbench::cli
