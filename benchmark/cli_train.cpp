// dspbench train: one cell, one result row.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "benchmark/grid.hpp"
#include "benchmark/output_file.hpp"
#include "core/atomic_file.hpp"
#include "core/dataset_file.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/file_format.hpp"
#include "data/action_noise.hpp"
#include "data/demonstrations.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "envs/env.hpp"
#include "core/profile.hpp"

namespace dspbench::cli {

namespace {
// "a, b or c": the help names what the registries hold, so a registered method is in it.
std::string either(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return out;
}
}  // namespace

Subcommand add_train(CLI::App& app) {
  struct Args {
    CellConfig cell;
    std::string profile = "quick", out, dataset;
    int threads = 1;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("train", "Generate data, train one method, evaluate, write one result row");
  sub->add_option("--task", a->cell.task, "Task name")->required();
  sub->add_option("--method", a->cell.method,
                  either(method_registry().names()) + " (`dspbench methods` lists their labels and options)")
      ->required();
  add_number(sub, "--clean", a->cell.clean, "Clean episodes N")->required();
  add_number(sub, "--perturbed", a->cell.perturbed, "Perturbed episodes Ñ");
  sub->add_option("--noise", a->cell.noise, either(noise_names()))->capture_default_str();
  sub->add_option("--threshold", a->cell.threshold, "DSP threshold (" + either(thresholds::threshold_names()) + ")")
      ->capture_default_str();
  sub->add_option("--mode", a->cell.mode, "DSP filtering mode: online or offline")->capture_default_str();
  add_bool(sub, "--filter-clean", a->cell.filter_clean,
           "DSP: let samples of the clean set D be dropped too (default false: only D̃ is filtered, as the paper writes)");
  add_number(sub, "--seed", a->cell.seed, "Seed of everything in the cell")->required();
  sub->add_option("--profile", a->profile, "Profile name or .toml path")->capture_default_str();
  add_number(sub, "--threads", a->threads, "Threads for simulation, and up to two for training (results do not depend on it)",
             1, kMaxThreads);
  sub->add_option("--out", a->out, "Result CSV to write (atomically)")->required();
  sub->add_option("--dataset", a->dataset,
                  "Train on the first --clean / --perturbed episodes of this file (written by `dspbench expert "
                  "--save`) instead of generating them; its task, noise and perturb share must match");
  sub->add_flag("--force", a->force, "Replace --out (and its .filter.csv, .curve.csv and .diagnosis.csv) even when it is not a dspbench result file");
  return {sub, [a] {
            // Before anything else: a bad --out must not cost a training run.
            demand_output_path("--out", a->out, "results", a->force, {a->dataset});
            demand_output_path("--out", a->out + ".filter.csv", "filter_log", a->force, {a->dataset});
            demand_output_path("--out", a->out + ".curve.csv", "curve", a->force, {a->dataset});
            for (const auto& log : find_method(a->cell.method).logs)
              demand_output_path("--out", a->out + log.suffix, log.kind, a->force, {a->dataset});
            const Profile profile = load_profile(a->profile);
            demand_profile_runs_here(profile, a->profile);
            a->cell.validate();
            PlannedCell planned;
            planned.config = a->cell;
            demand_memory_for({planned}, profile, 1, a->profile);
            std::unique_ptr<DemoSet> given;
            if (!a->dataset.empty()) {
              demand_dataset_file_reading("--dataset", profile);
              const DatasetFile file = read_dataset_file(a->dataset);
              DSP_DEMAND(file.task == a->cell.task, "dataset '" << a->dataset << "' holds " << file.task
                                                                << " demonstrations, not " << a->cell.task);
              // A file re-sealed under another task name would otherwise fail deep in training
              // ("Mlp::forward expects 4x10, got 4x22"), naming neither the file nor the task.
              const TaskSpec& spec = task_spec(a->cell.task);
              for (const Dataset* set : {&file.clean, &file.perturbed})
                DSP_DEMAND(set->size() == 0 || (set->input_dim() == spec.policy_input_dim() && set->act_dim() == spec.act_dim),
                           "dataset '" << a->dataset << "' has rows of " << set->input_dim() << " policy inputs and "
                                       << set->act_dim() << " actions, but " << a->cell.task << " has "
                                       << spec.policy_input_dim() << " and " << spec.act_dim
                                       << " (a file of another task under this one's name?)");
              if (a->cell.perturbed > 0)
                DSP_DEMAND(file.noise == a->cell.noise, "dataset '" << a->dataset << "' has " << file.noise
                                                                    << " noise, --noise is " << a->cell.noise);
              if (a->cell.perturbed > 0)
                DSP_DEMAND(file.perturb_share == profile.perturb_share,
                           "dataset '" << a->dataset << "' was written with perturb_share " << file.perturb_share
                                       << ", profile '" << profile.name << "' has " << profile.perturb_share);
              given = std::make_unique<DemoSet>(demos_from_file(file, a->cell.clean, a->cell.perturbed, a->dataset));
            }
            const CellRun run = run_cell(a->cell, profile, a->threads, given.get());
            // One unit, the row last: a result file implies its log, and a full disk leaves neither.
            std::vector<std::pair<std::string, std::string>> files;
            if (!run.filter_log.empty())
              file_format::add_sealed_files(files, a->out + ".filter.csv", "filter_log", filter_log_csv(run.filter_log));
            if (!run.curve.empty())
              file_format::add_sealed_files(files, a->out + ".curve.csv", "curve", curve_csv(run.curve));
            for (const auto& log : run.logs) file_format::add_sealed_files(files, a->out + log.suffix, log.kind, log.body);
            file_format::add_sealed_files(files, a->out, "results", to_csv({run.row}));
            write_files_atomically(files);
            const std::string status = run.row.get("status") == "ok"
                                           ? std::string("ok")
                                           : run.row.get("status") + ": " + run.row.get("failure") + "; scored 0";
            std::printf("%s %s: success rate %s (%s) in %ss -> %s\n", a->cell.task.c_str(), a->cell.method.c_str(),
                        run.row.get("success_rate").c_str(), status.c_str(), run.row.get("wall_seconds").c_str(),
                        a->out.c_str());
            return run.row.get("status") == "ok" ? 0 : 3;
          }};
}

}  // namespace dspbench::cli
