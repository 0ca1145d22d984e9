// ECMReach-v0 (§10B) and MisOrient-v0 (§10C): the two ECM tasks without cubes.
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/ecm_env.hpp"
#include "envs/tasks.hpp"
#include "envs/psm_kinematics.hpp"

namespace dspbench {
namespace {

using Eigen::Vector3d;

const Vector3d kReachLow(0.45, -0.05, 0.60);
const Vector3d kReachHigh(0.55, 0.05, 0.70);

[[noreturn]] void no_perturbations(const std::string& task, int perturbation) {
  DSP_FAIL(task << " has no perturbation " << perturbation
                << ": the paper defines no trajectory perturbations for ECM tasks; only 0 (clean) is valid");
}

class EcmReachExpert : public Expert {
 public:
  explicit EcmReachExpert(const EcmReachEnv& env) : env_(env) {}
  // SurRoL's law max-abs normalises d = (g - a) / 1 cm before the gain 0.2: at most 2 mm per step,
  // so goals near the far corners of the box (10 cm away in z) stay unreached after 50 steps
  // (0.975 of 200 episodes). We normalise after the gain instead, as for MisOrient: the same
  // law within 1 cm of the goal, up to 1 cm per step (the action's full scale) further out.
  VecD act() override {
    const Vector3d goal_rcm = ecm::rcm_world_pose().inverse() * env_.goal();
    Vector3d a = 0.2 * (goal_rcm - env_.end_position_rcm()) / 0.01;
    const double largest = a.cwiseAbs().maxCoeff();
    if (largest > 1.0) a /= largest;
    return VecD(a);
  }
  bool deviating() const override { return false; }

 private:
  const EcmReachEnv& env_;
};

class MisOrientExpert : public Expert {
 public:
  explicit MisOrientExpert(const MisOrientEnv& env) : env_(env) {}
  // SurRoL's law is 0.3 * clip(m / 3 deg, -1, 1): at most 0.9 deg of roll per step, which under
  // the motor lag leaves ~12 % of the starts with |m| > 0.7 rad unfinished after 50 steps. We
  // saturate after the gain instead, clip(0.3 * m / 3 deg, -1, 1): the same law within
  // |m| < 3 deg, up to 3 deg per step further out.
  VecD act() override {
    VecD a(1);
    a[0] = std::clamp(0.3 * env_.misorientation() / (3.0 * ecm::kDeg), -1.0, 1.0);
    return a;
  }
  bool deviating() const override { return false; }

 private:
  const MisOrientEnv& env_;
};

}  // namespace

// ---------------------------------------------------------------- ECMReach
const TaskSpec& EcmReachEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "ECMReach";
    s.arm = "ECM";
    s.description =
        "ECM moves its camera end (position steps of 1 cm per unit in the RCM frame) to a goal in a "
        "10 cm box; success within 5 mm.";
    s.obs_dim = 6;
    s.goal_dim = 3;
    s.act_dim = 3;
    s.horizon = 50;
    return s;
  }();
  return spec;
}

void EcmReachEnv::setup_scene(Rng& /*rng*/) {
  reset_joints(ecm::position_ik(ecm::rcm_world_pose().inverse() * Vector3d(0.5, 0, 0.70), 0.0));
}

void EcmReachEnv::sample_goal(Rng& rng) {
  for (int i = 0; i < 3; ++i) goal_[i] = rng.uniform(kReachLow[i], kReachHigh[i]);
}

void EcmReachEnv::apply_action(const double* a) { command_dmove(Vector3d(a[0], a[1], a[2])); }

StepResult EcmReachEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(6);
  write_robot_state(r.observation.data());
  r.desired_goal = goal_;
  score_sparse(r, finite, [&] { return (end_world().translation() - goal_).norm() < kSuccessDistance; });
  return r;
}

void EcmReachEnv::append_task_state(std::vector<double>& out) const { out.insert(out.end(), goal_.data(), goal_.data() + 3); }

std::unique_ptr<Expert> EcmReachEnv::make_expert(int perturbation, Rng& /*rng*/) {
  DSP_DEMAND(world_ != nullptr, "ECMReach: make_expert() called before reset()");
  if (perturbation != 0) no_perturbations("ECMReach", perturbation);
  return std::make_unique<EcmReachExpert>(*this);
}

// ---------------------------------------------------------------- MisOrient
const TaskSpec& MisOrientEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "MisOrient";
    s.arm = "ECM";
    s.description =
        "ECM starts at random joints and rolls its camera (3 deg per unit) until the view of the ground "
        "plane is aligned with the natural orientation; success when the misorientation is below 0.01 rad.";
    s.obs_dim = 9;
    s.goal_dim = 1;
    s.act_dim = 1;
    s.horizon = 50;
    return s;
  }();
  return spec;
}

void MisOrientEnv::setup_scene(Rng& rng) {
  ecm::Joints q;
  q[0] = rng.uniform(-45 * ecm::kDeg, 45 * ecm::kDeg);
  q[1] = rng.uniform(-22.5 * ecm::kDeg, 33.2 * ecm::kDeg);
  q[2] = rng.uniform(0.0, 0.24);
  q[3] = rng.uniform(-45 * ecm::kDeg, 45 * ecm::kDeg);
  reset_joints(q);
}

double MisOrientEnv::misorientation() const {
  const Eigen::Isometry3d reference = ecm::rcm_world_pose() * ecm::dh_forward(ecm::Joints{}, 4) * ecm::end_T_tip();
  return ecm::misorientation(tip_world(), reference);
}

void MisOrientEnv::apply_action(const double* a) { command_droll(a[0]); }

StepResult MisOrientEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(9);
  write_robot_state(r.observation.data());
  const Vector3d e = psm::euler_xyz(tip_world().linear());
  for (int i = 0; i < 3; ++i) r.observation[6 + i] = e[i];
  r.desired_goal = VecD::Zero(1);
  const double m = misorientation();
  score_sparse(r, finite && std::isfinite(m), [&] { return std::abs(m) < kSuccessAngle; });
  return r;
}

std::unique_ptr<Expert> MisOrientEnv::make_expert(int perturbation, Rng& /*rng*/) {
  DSP_DEMAND(world_ != nullptr, "MisOrient: make_expert() called before reset()");
  if (perturbation != 0) no_perturbations("MisOrient", perturbation);
  return std::make_unique<MisOrientExpert>(*this);
}

std::unique_ptr<Env> make_ecm_reach() { return std::make_unique<EcmReachEnv>(); }
std::unique_ptr<Env> make_mis_orient() { return std::make_unique<MisOrientEnv>(); }

}  // namespace dspbench
