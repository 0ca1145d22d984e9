// Task interface: a read-only TaskSpec (what a task is) apart from the mutable episode
// state an Env holds (what is happening now), as MuJoCo splits mjModel from mjData.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/registry.hpp"
#include "core/tensor.hpp"

namespace dspbench {

class Rng;

// One trajectory-level perturbation of a task's expert (paper appendix), e.g. {1, "didnt_reach"}.
struct PerturbationType {
  int number = 0;
  std::string name;
  std::string description;
};

// Everything a learner or a report may know about a task before an episode starts.
struct TaskSpec {
  std::string name;         // e.g. "NeedleReach"
  std::string arm;          // "PSM", "Bi-PSM" or "ECM"
  std::string description;
  int obs_dim = 0;          // robot/object observation (SurRoL's "observation")
  int goal_dim = 0;         // desired goal appended for the policy (DEX concatenates it)
  int act_dim = 0;
  int horizon = 0;          // env steps per episode
  std::vector<PerturbationType> perturbations;

  int policy_input_dim() const { return obs_dim + goal_dim; }
  // The action dimensions that command a jaw, which acts by its sign: a PSM's action is
  // (dx, dy, dz, rotation, jaw), a Bi-PSM's PSM1's then PSM2's; an ECM has no jaw.
  std::vector<int> jaw_dims() const {
    if (arm == "PSM") return {4};
    if (arm == "Bi-PSM") return {4, 9};
    return {};
  }
};

struct StepResult {
  VecD observation;   // size obs_dim
  VecD desired_goal;  // size goal_dim
  bool success = false;
  double reward = 0.0;
  // False when the physics state turned non-finite; the episode must end as a failure.
  bool finite = true;
};

// Env::step's action: each entry clipped to [-1, 1] into `out` (action.size() of them); false,
// and `out` incomplete, when an entry is not finite (the step then ends the episode as a failure).
inline bool clipped_action(const VecD& action, double* out) {
  for (Eigen::Index i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) return false;
    out[i] = std::clamp(action[i], -1.0, 1.0);
  }
  return true;
}

// SurRoL's sparse outcome of a step: finite when the physics state (`finite`) and the observation
// are; a success only then, by `success()` (not called otherwise); reward 0 on success, else -1.
template <class Success>
void score_sparse(StepResult& r, bool finite, Success&& success) {
  r.finite = finite && r.observation.allFinite();
  r.success = r.finite && success();
  r.reward = r.success ? 0.0 : -1.0;
}

// A scripted expert for one episode. Created after Env::reset; reads privileged state.
class Expert {
 public:
  virtual ~Expert() = default;
  // The action the expert (or its perturbed variant) takes in the current state.
  virtual VecD act() = 0;
  // True from the first step at which this variant's actions deviate from the clean
  // expert's: the ground-truth label for trajectory-level perturbations.
  virtual bool deviating() const = 0;
  // The waypoint the next action heads for (its index in the variant's list), or -1 for an
  // expert without waypoints. A change from one step to the next is a waypoint switch, where
  // the expert's action changes direction (the filter diagnosis classifies its drops by it).
  virtual int waypoint() const { return -1; }
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const TaskSpec& spec() const = 0;
  // Rebuilds the physics world and samples the scene from `seed`; returns the first observation.
  virtual StepResult reset(uint64_t seed) = 0;
  // Applies one action (clipped to [-1, 1]) and simulates one control period.
  virtual StepResult step(const VecD& action) = 0;
  // Expert for the current episode; `perturbation` 0 is the clean expert, otherwise a
  // PerturbationType::number of this task. `rng` drives any randomness the variant needs.
  virtual std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) = 0;
  // Digest-friendly raw state (all body poses and joint values), for determinism tests.
  virtual std::vector<double> state_vector() const = 0;
};

// Registry entry, as in Bullet's example browser: a new task is one file plus one line
// in envs/registry.cpp.
struct TaskEntry {
  std::string name;
  std::string description;
  std::unique_ptr<Env> (*factory)();
  // CPU-seconds per env step (physics + expert), BM_EnvStep on the development machine; the
  // sweep's cost model uses it. 0.0005 for a task not measured yet.
  double step_seconds = 0.0005;
};

// Mutable only for add() at start-up (see core/registry.hpp).
Registry<TaskEntry>& task_registry();
// Throws Error naming the unknown task and the nearest registered name.
std::unique_ptr<Env> make_env(const std::string& name);
const TaskSpec& task_spec(const std::string& name);

}  // namespace dspbench
