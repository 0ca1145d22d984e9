// Every method trains and evaluates on every PSM and Bi-PSM task with action- and trajectory-level noise
// (smoke profile: the path runs end to end; the numbers mean nothing at this size).
#include <gtest/gtest.h>

#include "benchmark/cell.hpp"
#include "core/profile.hpp"
#include "envs/env.hpp"

namespace dspbench {
namespace {

TEST(MethodsOnTasks, EveryMethodRunsOnEveryPsmAndBiPsmTaskWithBothNoiseLevels) {
  Profile profile = load_profile("smoke");
  profile.eval_episodes = 2;
  int cells = 0;
  for (const auto& entry : task_registry()) {
    const TaskSpec& spec = task_spec(entry.name);
    if ((spec.arm != "PSM" && spec.arm != "Bi-PSM") || spec.perturbations.empty()) continue;
    for (const std::string method : {"bc", "dp", "dsp"}) {
      for (const std::string noise : {"gaussian", "type1"}) {
        CellConfig cell;
        cell.task = spec.name;
        cell.method = method;
        cell.clean = 2;
        cell.perturbed = 2;
        cell.noise = noise;
        cell.seed = 1;
        if (noise == "type1") cell.threshold = "strict";  // the paper's choice for trajectory noise
        const CellRun run = run_cell(cell, profile, 2);
        EXPECT_EQ(run.row.get("status"), "ok") << spec.name << " " << method << " " << noise;
        EXPECT_EQ(run.row.get("task"), spec.name);
        EXPECT_EQ(std::stoi(run.row.get("demo_perturbed_transitions")), 2 * spec.horizon);
        EXPECT_GT(std::stoi(run.row.get("demo_perturbed_labelled")), 0) << spec.name << " " << noise;
        if (method == "dsp") {
          EXPECT_FALSE(run.filter_log.empty());
        }
        ++cells;
      }
    }
  }
  EXPECT_GE(cells, 6 * 3 * 2);
}

}  // namespace
}  // namespace dspbench
