// Action-level perturbations of the paper's appendix.
#pragma once

#include <string>
#include <vector>

#include "core/tensor.hpp"

namespace dspbench {

class Rng;

struct ActionNoise {
  std::string name;          // "gaussian", "uniform", "poisson"
  double dimension_probability = 0.5;
  double gaussian_mean = 0.05, gaussian_stddev = 0.2;
  double uniform_half_width = 0.2;
  double poisson_rate = 0.2;

  // Adds noise to each dimension with probability `dimension_probability`. Returns true when
  // at least one dimension changed (a Poisson draw of 0 changes nothing).
  bool perturb(VecD& action, Rng& rng) const;
};

const std::vector<std::string>& action_noise_names();
bool is_action_noise(const std::string& name);
ActionNoise make_action_noise(const std::string& name);

// The noise names `dspbench train --noise` takes: the action-level ones and type1..type3.
const std::vector<std::string>& noise_names();
// Trajectory-level type number for "type1".."type3", or 0 for the others.
int trajectory_type(const std::string& noise);

}  // namespace dspbench
