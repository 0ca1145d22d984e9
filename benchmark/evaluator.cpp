#include "benchmark/evaluator.hpp"

#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/parallel.hpp"
#include "core/rng.hpp"
#include "data/demonstrations.hpp"
#include "envs/env.hpp"

namespace dspbench {

EvalResult evaluate_policy(const std::string& task, Policy& policy, int episodes, uint64_t seed, int threads,
                           Rng& policy_rng) {
  DSP_DEMAND(episodes > 0, "the number of evaluation episodes must be positive, got " << episodes);
  const TaskSpec spec = task_spec(task);
  std::vector<std::unique_ptr<Env>> envs(episodes);
  std::vector<StepResult> states(episodes);
  std::vector<uint8_t> alive(episodes, 1);
  std::vector<double> returns(episodes, 0.0);
  parallel_for(episodes, threads, [&](int i) {
    envs[i] = make_env(task);
    states[i] = envs[i]->reset(episode_seed(seed, "eval", i));
  });

  MatRM inputs(episodes, spec.policy_input_dim());
  MatRM actions(episodes, spec.act_dim);
  EvalResult result;
  const int fault_actions = fault_step("eval.actions"), fault_physics = fault_step("eval.physics");
  std::vector<int> died_at(episodes, -1);
  for (int t = 0; t < spec.horizon; ++t) {
    for (int i = 0; i < episodes; ++i) {
      for (int j = 0; j < spec.obs_dim; ++j) inputs(i, j) = static_cast<float>(states[i].observation[j]);
      for (int j = 0; j < spec.goal_dim; ++j) inputs(i, spec.obs_dim + j) = static_cast<float>(states[i].desired_goal[j]);
    }
    policy.act(inputs, actions, policy_rng);
    if (t + 1 == fault_actions) actions(0, 0) = std::numeric_limits<float>::quiet_NaN();
    bool finite = true;
    for (int i = 0; i < episodes && finite; ++i)
      finite = !alive[i] || actions.row(i).allFinite();
    if (!finite) {  // a diverged policy: the cell stops here and is recorded as failed
      result.non_finite_action_step = t + 1;
      std::fprintf(stderr, "dspbench: %s evaluation: the policy returned non-finite actions at step %d; the run "
                   "is recorded as failed (scored 0)\n", task.c_str(), t + 1);
      break;
    }
    parallel_for(episodes, threads, [&](int i) {
      if (!alive[i]) return;
      const VecD action = actions.row(i).cast<double>().transpose();
      states[i] = envs[i]->step(action);
      if (t + 1 == fault_physics && i == 0) states[i].finite = false;
      returns[i] += states[i].reward;
      if (!states[i].finite) {
        alive[i] = 0;
        died_at[i] = t + 1;
      }
    });
  }
  for (int i = 0; i < episodes; ++i)
    if (died_at[i] > 0)
      std::fprintf(stderr, "dspbench: %s evaluation episode %d: the physics state turned non-finite at step %d; "
                   "the episode ends as a failure\n", task.c_str(), i, died_at[i]);
  result.episodes = episodes;
  for (int i = 0; i < episodes; ++i) {
    if (!alive[i]) {
      ++result.non_finite_episodes;
      continue;
    }
    result.successes += states[i].success ? 1 : 0;
    result.mean_return += returns[i] / episodes;
  }
  return result;
}

}  // namespace dspbench
