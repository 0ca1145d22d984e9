#include "data/action_noise.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/provenance.hpp"
#include "core/rng.hpp"

namespace dspbench {

bool ActionNoise::perturb(VecD& action, Rng& rng) const {
  bool changed = false;
  for (int j = 0; j < action.size(); ++j) {
    // Draw the coin and the value for every dimension, so the stream does not depend on outcomes.
    const bool apply = rng.bernoulli(dimension_probability);
    double value = 0.0;
    if (name == "gaussian") value = rng.normal(gaussian_mean, gaussian_stddev);
    else if (name == "uniform") value = rng.uniform(-uniform_half_width, uniform_half_width);
    else value = static_cast<double>(rng.poisson(poisson_rate));
    if (apply && value != 0.0) {
      action[j] += value;
      changed = true;
    }
  }
  return changed;
}

const std::vector<std::string>& action_noise_names() {
  static const std::vector<std::string> names = {"gaussian", "uniform", "poisson"};
  return names;
}

bool is_action_noise(const std::string& name) {
  const auto& names = action_noise_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

const std::vector<std::string>& noise_names() {
  static const std::vector<std::string> names = {"gaussian", "uniform", "poisson", "type1", "type2", "type3"};
  return names;
}

ActionNoise make_action_noise(const std::string& name) {
  DSP_DEMAND(is_action_noise(name), unknown_name_message("action noise", name, action_noise_names()));
  ActionNoise noise;
  noise.name = name;
  return noise;
}

int trajectory_type(const std::string& noise) {
  if (noise == "type1") return 1;
  if (noise == "type2") return 2;
  if (noise == "type3") return 3;
  return 0;
}

}  // namespace dspbench
