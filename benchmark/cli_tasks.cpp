// dspbench tasks, dspbench expert: what the tasks are and how well their experts do.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "benchmark/cli.hpp"
#include "core/error.hpp"
#include "core/provenance.hpp"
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
  DSP_DEMAND(false, unknown_name_message("perturbation of " + spec.name, perturb, known));
  return 0;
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
    std::string task, perturb;
    int episodes = 100, threads = 1;
    uint64_t seed = 1;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("expert", "Roll out the scripted expert and print its success rate");
  sub->add_option("--task", a->task, "Task name (see `dspbench tasks`)")->required();
  sub->add_option("--episodes", a->episodes, "Number of episodes")->capture_default_str();
  sub->add_option("--seed", a->seed, "Seed of the scene stream")->capture_default_str();
  sub->add_option("--perturb", a->perturb, "Trajectory perturbation: its number or name (default: clean expert)");
  sub->add_option("--threads", a->threads, "Episodes simulated at once")->capture_default_str();
  sub->add_flag("--json", a->json, "Print one JSON object");
  return {sub, [a] {
            DSP_DEMAND(a->threads > 0, "--threads must be positive, got " << a->threads);
            const TaskSpec& spec = task_spec(a->task);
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
