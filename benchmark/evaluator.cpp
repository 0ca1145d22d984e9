#include "benchmark/evaluator.hpp"

#include <memory>
#include <vector>

#include "core/error.hpp"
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
  for (int t = 0; t < spec.horizon; ++t) {
    for (int i = 0; i < episodes; ++i) {
      for (int j = 0; j < spec.obs_dim; ++j) inputs(i, j) = static_cast<float>(states[i].observation[j]);
      for (int j = 0; j < spec.goal_dim; ++j) inputs(i, spec.obs_dim + j) = static_cast<float>(states[i].desired_goal[j]);
    }
    policy.act(inputs, actions, policy_rng);
    parallel_for(episodes, threads, [&](int i) {
      if (!alive[i]) return;
      VecD action = actions.row(i).cast<double>().transpose();
      if (!action.allFinite()) action.setZero();  // a diverged policy acts as "do nothing"
      states[i] = envs[i]->step(action);
      returns[i] += states[i].reward;
      if (!states[i].finite) alive[i] = 0;
    });
  }
  EvalResult result;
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
