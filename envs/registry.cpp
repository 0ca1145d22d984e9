#include <mutex>

#include "envs/env.hpp"
#include "envs/tasks.hpp"

namespace dspbench {

// A new task: its env in its own file, its factory declared in envs/tasks.hpp, one line here.
// step_seconds: BM_EnvStep CPU time on the development machine (2-vCPU Zen 5).
Registry<TaskEntry>& task_registry() {
  static Registry<TaskEntry> registry("task", {
      {"NeedleReach", "PSM tip reaches 2.5 cm above a needle on a tray pad", &make_needle_reach, 0.00030},
      {"GauzeRetrieve", "PSM picks gauze off a tray floor and carries it to a goal", &make_gauze_retrieve,
       0.00018},
      {"NeedlePick", "PSM grasps a needle on a tray pad and lifts its apex to a goal", &make_needle_pick,
       0.00042},
      {"PegTransfer", "PSM lifts a block off its peg and drops it over a goal peg", &make_peg_transfer, 0.0026},
      {"NeedleRegrasp", "PSM1 hands a needle over to PSM2, which carries it to a goal", &make_needle_regrasp,
       0.00023},
      {"BiPegTransfer", "PSM2 lifts a block, hands it to PSM1 above y = 0, PSM1 drops it on a goal peg",
       &make_bi_peg_transfer, 0.00525},  // six 6-hull blocks
      {"ECMReach", "ECM moves its camera end to a goal point (position steps)", &make_ecm_reach},
      {"MisOrient", "ECM rolls its camera back to the natural view orientation", &make_mis_orient},
      {"StaticTrack", "ECM centres a static cube among 18 distractors in its image", &make_static_track},
      {"ActiveTrack", "ECM keeps a cube moving on a closed spline at its image centre", &make_active_track},
  });
  return registry;
}

std::unique_ptr<Env> make_env(const std::string& name) { return task_registry().find(name).factory(); }

const TaskSpec& task_spec(const std::string& name) {
  // Specs are static per task class; building a throwaway env is cheap (no world until reset).
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::unique_ptr<Env>>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const TaskEntry& entry = task_registry().find(name);
  for (const auto& [cached_name, env] : cache) {
    if (cached_name == entry.name) return env->spec();
  }
  cache.emplace_back(entry.name, entry.factory());
  return cache.back().second->spec();
}

}  // namespace dspbench
