// dspbench stats, dspbench compare, dspbench page: the report's statistics, the nightly
// comparison and the HTML report page (all computed in report/).
#include <cmath>
#include <cstdio>
#include <memory>

#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "benchmark/experiment.hpp"
#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "report/compare.hpp"
#include "report/page.hpp"
#include "report/scores.hpp"

namespace dspbench::cli {

namespace {
// Replicates are held in memory (8 bytes each per statistic); more than this changes no digit
// a report prints and only exhausts memory.
constexpr std::size_t kMaxReps = 10000000;
}  // namespace

Subcommand add_stats(CLI::App& app) {
  struct Args {
    std::string scores;
    std::size_t reps = 50000;
    uint64_t seed = 0;
    double confidence = 0.95;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("stats", "IQM per method with a stratified-bootstrap CI, from a tidy score CSV");
  sub->add_option("--scores", a->scores, "CSV with columns method, task, seed, score (others ignored)")->required();
  add_number(sub, "--reps", a->reps, "Bootstrap replicates", std::size_t{1}, kMaxReps);
  add_number(sub, "--seed", a->seed, "Seed of the bootstrap draws");
  add_number(sub, "--confidence", a->confidence, "Two-sided interval size in (0, 1)", 0.0, 1.0);
  sub->add_flag("--json", a->json, "One JSON object keyed by method");
  return {sub, [a] {
            DSP_DEMAND(a->confidence > 0 && a->confidence < 1, "--confidence must be in (0, 1), got " << a->confidence);
            const auto scores = report::read_scores(a->scores);
            const auto summary = report::summarise_scores(scores, a->seed, a->reps, a->confidence);
            // Scores near ±1e308 overflow the sums of the IQM: an error, never inf or nan printed with exit 0.
            for (const auto& m : summary)
              DSP_DEMAND(std::isfinite(m.iqm.point) && std::isfinite(m.iqm.low) && std::isfinite(m.iqm.high),
                         "'" << a->scores << "': the IQM of method '" << m.method
                             << "' overflows double precision (its scores are too large in magnitude); rescale them");
            const std::string text = a->json ? report::summary_json(summary) : report::summary_text(summary);
            std::fputs(text.c_str(), stdout);
            return 0;
          }};
}

Subcommand add_compare(CLI::App& app) {
  struct Args {
    std::string baseline, candidate, grid = "paper";
    report::CompareOptions options;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "compare", "Compare two results directories per artefact (Holm across artefacts); exit 1 on a regression");
  sub->add_option("--baseline", a->baseline,
                  "Baseline results directory (with results.csv); default: the measured reference set the suite ships "
                  "(reference/, installed under share/dspbench/reference)");
  sub->add_option("--candidate", a->candidate, "Candidate results directory (with results.csv)")->required();
  sub->add_option("--grid", a->grid, "Grid whose tables a cell belongs to: 'paper' or a .toml file")->capture_default_str();
  add_number(sub, "--alpha", a->options.alpha, "Run-level false-alarm rate of the artefact gate", 0.0, 1.0);
  add_number(sub, "--margin", a->options.margin, "Tolerated drop of an artefact's mean success rate", 0.0, 1.0);
  add_number(sub, "--permutations", a->options.permutations, "Within-cell permutations of the gate's test", std::size_t{1}, std::size_t{1000000});
  add_number(sub, "--reps", a->options.reps, "Bootstrap replicates for the difference CI", std::size_t{1}, kMaxReps);
  add_number(sub, "--seed", a->options.seed, "Seed of the bootstrap draws");
  add_number(sub, "--confidence", a->options.confidence, "Two-sided interval size", 0.0, 1.0);
  sub->add_option("--baseline-bench", a->options.baseline_bench, "Google Benchmark JSON of the baseline (default DIR/micro.json)");
  sub->add_option("--candidate-bench", a->options.candidate_bench, "Google Benchmark JSON of the candidate (default DIR/micro.json)");
  add_number(sub, "--speed-tolerance", a->options.speed_tolerance, "Allowed slowdown fraction", 0.0, 100.0);
  sub->add_flag("--json", a->json, "Machine-readable output");
  return {sub, [a] {
            DSP_DEMAND(a->options.confidence > 0 && a->options.confidence < 1,
                       "--confidence must be in (0, 1), got " << a->options.confidence);
            DSP_DEMAND(a->options.alpha > 0 && a->options.alpha < 1, "--alpha must be in (0, 1), got " << a->options.alpha);
            DSP_DEMAND(a->options.permutations > 0, "--permutations must be positive, got " << a->options.permutations);
            if (a->baseline.empty()) {
              a->baseline = data_path("reference");
              std::fprintf(stderr, "compare: baseline is the shipped reference set %s (reference/README.md)\n",
                           a->baseline.c_str());
            }
            const report::ReportLayout layout = report_layout(load_grid(a->grid));
            a->options.tables = layout.tables;
            a->options.names = layout.names;
            const auto c = report::compare_results(a->baseline, a->candidate, a->options);
            const std::string text = a->json ? report::comparison_json(c) : report::comparison_text(c);
            std::fputs(text.c_str(), stdout);
            return c.regressions ? 1 : 0;
          }};
}

Subcommand add_page(CLI::App& app) {
  struct Args {
    std::string results = "results", profile, grid = "paper";
    bool no_paper = false;
    report::ReportOptions options;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "page", "Write DIR/report/: the paper's tables, figures, claim check and report.html from a results directory");
  sub->add_option("--results", a->results, "Results directory (with results.csv)")->capture_default_str();
  auto* profile_flag = sub->add_option(
      "--profile", a->profile, "Profile named in captions (default: DIR/experiment.toml's, else from the result rows)");
  auto* grid_flag = sub->add_option("--grid", a->grid,
                                    "Grid declaring the tables: 'paper' or a .toml file (default: DIR/experiment.toml's, else paper)")
                        ->capture_default_str();
  add_number(sub, "--reps", a->options.reps, "Bootstrap replicates", 1, static_cast<int>(kMaxReps));
  add_number(sub, "--seed", a->options.seed, "Seed of the bootstrap draws");
  sub->add_flag("--no-paper", a->no_paper, "Tables without the paper's numbers (no paper/reported.csv needed)");
  return {sub, [a, profile_flag, grid_flag] {
            // A results directory `dspbench run` made says its grid and profile; a flag still wins.
            if (has_sealed_experiment(a->results)) {
              const Experiment e = read_sealed_experiment(a->results);
              if (profile_flag->count() == 0) a->profile = load_profile(e.profile).name;
              if (grid_flag->count() == 0) a->grid = e.grid;
            }
            a->options.paper = !a->no_paper;
            const auto written = report::write_report(a->results, a->profile, report_layout(load_grid(a->grid)), a->options);
            for (const auto& note : written.notes) std::fprintf(stderr, "dspbench: %s\n", note.c_str());
            for (const auto& path : written.files) std::printf("wrote: %s\n", path.c_str());
            std::printf("page: %s\n", written.page.c_str());
            return 0;
          }};
}

}  // namespace dspbench::cli
