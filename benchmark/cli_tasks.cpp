// dspbench tasks, dspbench expert: what the tasks are and how well their experts do.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "benchmark/output_file.hpp"
#include "core/atomic_file.hpp"
#include "core/dataset_file.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/provenance.hpp"
#include "data/action_noise.hpp"
#include "data/demonstrations.hpp"
#include "envs/env.hpp"

namespace dspbench::cli {

namespace {
// "--perturb 2" or "--perturb didnt_grasp" → the task's perturbation number (0 = clean).
int resolve_perturbation(const TaskSpec& spec, const std::string& perturb) {
  if (perturb.empty() || perturb == "none" || perturb == "0") return 0;
  std::vector<std::string> known;
  for (const auto& p : spec.perturbations) {
    if (p.name == perturb || std::to_string(p.number) == perturb) return p.number;
    known.push_back(std::to_string(p.number) + "/" + p.name);
  }
  DSP_FAIL(unknown_name_message("perturbation of " + spec.name, perturb, known));
}
}  // namespace

Subcommand add_tasks(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("tasks", "List every registered task");
  sub->add_flag("--json", *json, "Print JSON instead of a table");
  return {sub, [json] {
            nlohmann::json all = nlohmann::json::array();
            if (!*json)
              std::printf("%-14s %-7s %4s %5s %4s %8s  %s\n", "task", "arm", "obs", "goal", "act", "horizon",
                          "trajectory perturbations");
            for (const auto& entry : task_registry()) {
              const TaskSpec& s = task_spec(entry.name);
              std::string perturbations;
              nlohmann::json plist = nlohmann::json::array();
              for (const auto& p : s.perturbations) {
                perturbations += (perturbations.empty() ? "" : ", ") + std::to_string(p.number) + " " + p.name;
                plist.push_back({{"number", p.number}, {"name", p.name}, {"description", p.description}});
              }
              if (*json)
                all.push_back({{"task", s.name}, {"arm", s.arm}, {"obs_dim", s.obs_dim}, {"goal_dim", s.goal_dim},
                               {"act_dim", s.act_dim}, {"horizon", s.horizon}, {"perturbations", plist}});
              else
                std::printf("%-14s %-7s %4d %5d %4d %8d  %s\n", s.name.c_str(), s.arm.c_str(), s.obs_dim, s.goal_dim,
                            s.act_dim, s.horizon, perturbations.empty() ? "-" : perturbations.c_str());
            }
            if (*json) std::cout << all.dump(2) << "\n";
            return 0;
          }};
}

Subcommand add_expert(CLI::App& app) {
  struct Args {
    std::string task, perturb, save, noise = "none", profile = "quick";
    int episodes = 100, threads = 1, perturbed = 0;
    uint64_t seed = 1;
    bool json = false, force = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("expert", "Roll out the scripted expert and print its success rate, or --save its demonstrations to a dataset file");
  sub->add_option("--task", a->task, "Task name (see `dspbench tasks`)")->required();
  add_number(sub, "--episodes", a->episodes, "Number of episodes");
  add_number(sub, "--seed", a->seed, "Seed of the scene stream");
  sub->add_option("--perturb", a->perturb, "Trajectory perturbation: its number or name (default: clean expert)");
  add_number(sub, "--threads", a->threads, "Episodes simulated at once", 1, kMaxThreads);
  sub->add_flag("--json", a->json, "Print one JSON object");
  sub->add_option("--save", a->save,
                  "Write demonstrations to FILE instead (a versioned, checksummed dspbench dataset file for "
                  "`train --dataset`): --episodes successful clean-expert episodes (D) and --perturbed episodes "
                  "(D~) with --noise, as `train` would generate them with this --seed and --profile");
  add_number(sub, "--perturbed", a->perturbed, "With --save: perturbed episodes to add");
  sub->add_option("--noise", a->noise, "With --save: gaussian, uniform, poisson, type1, type2 or type3")
      ->capture_default_str();
  sub->add_option("--profile", a->profile, "With --save: profile whose perturb_share is used")->capture_default_str();
  sub->add_flag("--force", a->force, "With --save: replace the file even when it is not a dspbench dataset");
  return {sub, [a] {
            const TaskSpec& spec = task_spec(a->task);
            DSP_DEMAND(a->episodes > 0 || (!a->save.empty() && a->episodes == 0 && a->perturbed > 0),
                       "--episodes must be positive, got " << a->episodes);
            DSP_DEMAND(a->episodes <= kMaxEpisodes, "--episodes must be at most " << kMaxEpisodes << ", got " << a->episodes);
            if (!a->save.empty()) {
              DSP_DEMAND(a->perturb.empty(), "--perturb does not apply to --save (use --perturbed and --noise)");
              DSP_DEMAND(a->perturbed >= 0, "--perturbed must not be negative, got " << a->perturbed);
              DSP_DEMAND(a->perturbed <= kMaxEpisodes,
                         "--perturbed must be at most " << kMaxEpisodes << " episodes, got " << a->perturbed);
              if (a->perturbed > 0) DSP_DEMAND(a->noise != "none", "--perturbed " << a->perturbed << " needs --noise");
              if (a->noise != "none") {  // also with --perturbed 0: a typo is never ignored
                bool known = false;
                for (const auto& n : noise_names()) known = known || n == a->noise;
                DSP_DEMAND(known, unknown_name_message("noise", a->noise, noise_names()));
              }
              const Profile profile = load_profile(a->profile);
              demand_output_path("--save", a->save, "dataset", a->force);
              DemoOptions demo;
              demo.task = spec.name;
              demo.clean_episodes = a->episodes;
              demo.perturbed_episodes = a->perturbed;
              demo.noise = a->perturbed > 0 ? a->noise : "none";
              demo.perturb_share = profile.perturb_share;
              demand_dataset_file_reading("--save", profile);
              demo.seed = a->seed;
              demo.threads = a->threads;
              const DemoSet demos = generate_demonstrations(demo);
              write_dataset_file(a->save, dataset_file_of(demos, demo));
              std::printf("%s: %d clean episodes (%d transitions, %d attempts), %d perturbed (%d transitions) -> %s\n",
                          spec.name.c_str(), demos.clean.episodes, demos.clean.size(), demos.clean_attempts,
                          demos.perturbed.episodes, demos.perturbed.size(), a->save.c_str());
              return 0;
            }
            const int number = resolve_perturbation(spec, a->perturb);
            const ExpertStats stats = evaluate_expert(a->task, a->episodes, a->seed, number, a->threads);
            std::string perturb_name = "none";
            for (const auto& p : spec.perturbations)
              if (p.number == number) perturb_name = p.name;
            if (a->json) {
              nlohmann::json out = {{"task", spec.name}, {"episodes", stats.episodes},
                                    {"success_rate", stats.success_rate()}, {"perturb", perturb_name},
                                    {"seed", a->seed}};
              std::cout << out.dump() << "\n";
            } else {
              std::printf("%s expert (%s): %d/%d successful at the final step, success rate %.3f\n",
                          spec.name.c_str(), perturb_name.c_str(), stats.successes, stats.episodes,
                          stats.success_rate());
            }
            return 0;
          }};
}

}  // namespace dspbench::cli
