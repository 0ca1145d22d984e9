#include <algorithm>
#include <cctype>
#include <mutex>
#include <sstream>

#include "core/error.hpp"
#include "core/provenance.hpp"  // edit_distance: case-insensitive, so "needlereach" finds NeedleReach
#include "envs/ecm_tasks.hpp"
#include "envs/env.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

const TaskEntry& find_task(const std::string& name) {
  const auto& registry = task_registry();
  for (const TaskEntry& entry : registry) {
    if (entry.name == name) return entry;
  }
  const TaskEntry* nearest = nullptr;
  size_t best = 0;
  std::ostringstream known;
  for (const TaskEntry& entry : registry) {
    const size_t d = edit_distance(name, entry.name);
    if (!nearest || d < best) {
      nearest = &entry;
      best = d;
    }
    known << (&entry == &registry.front() ? "" : ", ") << entry.name;
  }
  DSP_DEMAND(false, "unknown task '" << name << "'; did you mean '" << (nearest ? nearest->name : "")
                                     << "'? (known: " << known.str() << ")");
  return registry.front();  // unreachable
}

}  // namespace

const std::vector<TaskEntry>& task_registry() {
  static const std::vector<TaskEntry> registry = [] {
    std::vector<TaskEntry> r;
    r.push_back({"NeedleReach", "PSM tip reaches 2.5 cm above a needle on a tray pad", &make_needle_reach});
    r.push_back({"GauzeRetrieve", "PSM picks gauze off a tray floor and carries it to a goal", &make_gauze_retrieve});
    r.push_back({"NeedlePick", "PSM grasps a needle on a tray pad and lifts its apex to a goal", &make_needle_pick});
    r.push_back({"PegTransfer", "PSM lifts a block off its peg and drops it over a goal peg", &make_peg_transfer});
    r.push_back({"NeedleRegrasp", "PSM1 hands a needle over to PSM2, which carries it to a goal", &make_needle_regrasp});
    r.push_back({"BiPegTransfer", "PSM2 lifts a block, hands it to PSM1 above y = 0, PSM1 drops it on a goal peg",
                 &make_bi_peg_transfer});
    r.push_back({"ECMReach", "ECM moves its camera end to a goal point (position steps)", &make_ecm_reach});
    r.push_back({"MisOrient", "ECM rolls its camera back to the natural view orientation", &make_mis_orient});
    r.push_back({"StaticTrack", "ECM centres a static cube among 18 distractors in its image", &make_static_track});
    r.push_back({"ActiveTrack", "ECM keeps a cube moving on a closed spline at its image centre", &make_active_track});
    return r;
  }();
  return registry;
}

std::unique_ptr<Env> make_env(const std::string& name) { return find_task(name).factory(); }

const TaskSpec& task_spec(const std::string& name) {
  // Specs are static per task class; building a throwaway env is cheap (no world until reset).
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::unique_ptr<Env>>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const TaskEntry& entry = find_task(name);
  for (const auto& [cached_name, env] : cache) {
    if (cached_name == entry.name) return env->spec();
  }
  cache.emplace_back(entry.name, entry.factory());
  return cache.back().second->spec();
}

}  // namespace dspbench
