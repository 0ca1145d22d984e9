// policy → evaluator: success rate over fresh scenes, with inference batched across episodes.
#pragma once

#include <cstdint>
#include <string>

#include "core/method.hpp"

namespace dspbench {

struct EvalResult {
  int episodes = 0;
  int successes = 0;              // successful at the final step (DEX's rule)
  int non_finite_episodes = 0;    // physics turned non-finite: counted as failures
  double mean_return = 0;
  // The policy returned NaN/Inf actions at this time step (1-based): evaluation stopped there and
  // the cell is a failed run (scored 0). -1 when every action was finite.
  int non_finite_action_step = -1;
  double success_rate() const { return episodes ? double(successes) / episodes : 0.0; }
};

// Runs `episodes` episodes in lock step: one policy call per time step for all of them, the
// physics of the episodes spread over `threads` threads. Scenes come from the "eval" seed
// stream, disjoint from the demonstration streams.
EvalResult evaluate_policy(const std::string& task, Policy& policy, int episodes, uint64_t seed, int threads,
                           Rng& policy_rng);

}  // namespace dspbench
