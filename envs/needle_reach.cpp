#include "envs/needle_reach.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/psm_scene.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Vector3d;

constexpr double S = psm::kScaling;
constexpr int kActDim = 5;
constexpr int kObsDim = 7;
constexpr int kGoalDim = 3;

// SurRoL's base-class workspace (the task's own WORKSPACE_LIMITS is never read), EEF = tip + 1.02 cm.
Workspace needle_reach_workspace() {
  return {Vector3d(0.50, -0.05, 0.675 + 0.0102) * S, Vector3d(0.60, 0.05, 0.745 + 0.0102) * S};
}

const Vector3d kTrayOrigin = Vector3d(0.55, 0, 0.6751) * S;

// Oracle law (§5): aim at `target` with steps of at most 0.3 action units per axis, and stop
// once within 1.5 cm (world) so the arm does not dither around the goal.
Vector3d oracle_delta(const Vector3d& target, const Vector3d& tip, bool* arrived) {
  Vector3d d = (target - tip) / 0.01;
  *arrived = d.norm() < 1.5;
  if (*arrived) return Vector3d::Zero();
  const double largest = d.cwiseAbs().maxCoeff();
  if (largest > 1.0) d /= largest;
  return 0.3 * d;
}

VecD to_action(const Vector3d& delta) {
  VecD a = VecD::Zero(kActDim);
  a.head<3>() = delta;
  return a;
}

// Clean oracle and the two trajectory-level perturbations of the paper's appendix. A variant is
// a list of tip targets visited in order with the clean law; the clean expert's list is {goal}.
class NeedleReachExpert : public Expert {
 public:
  NeedleReachExpert(const NeedleReachEnv& env, std::vector<Vector3d> targets) : env_(env), targets_(std::move(targets)) {}

  VecD act() override {
    const Vector3d tip = env_.tip_position();
    bool arrived = false;
    const Vector3d clean = oracle_delta(env_.goal(), tip, &arrived);
    Vector3d delta = oracle_delta(targets_[current_], tip, &arrived);
    // An intermediate target counts as reached once the law would stop there; move on at once.
    while (arrived && current_ + 1 < targets_.size()) {
      ++current_;
      delta = oracle_delta(targets_[current_], tip, &arrived);
    }
    if (delta != clean) deviating_ = true;
    return to_action(delta);
  }

  bool deviating() const override { return deviating_; }
  int waypoint() const override { return static_cast<int>(current_); }

 private:
  const NeedleReachEnv& env_;
  std::vector<Vector3d> targets_;
  size_t current_ = 0;
  bool deviating_ = false;
};

// A horizontal offset of random direction and length in [lo, hi], raised by up to `rise`.
Vector3d random_offset(Rng& rng, double lo, double hi, double rise) {
  const double angle = rng.uniform(-psm::kPi, psm::kPi);
  const double length = rng.uniform(lo, hi);
  return Vector3d(length * std::cos(angle), length * std::sin(angle), rng.uniform(0.0, rise));
}

}  // namespace

NeedleReachEnv::NeedleReachEnv() = default;
NeedleReachEnv::~NeedleReachEnv() {
  // The arm's bodies live in the world; drop the arm's pointers first.
  arm_.reset();
  world_.reset();
}

const TaskSpec& NeedleReachEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "NeedleReach";
    s.arm = "PSM";
    s.description =
        "Single PSM moves its closed tool tip to 2.5 cm (world units) above the apex of a needle "
        "resting on a tray pad; success when the tip is within 0.025 of the goal.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "didnt_reach",
         "Fails to achieve the target coordinates: the expert settles at a point 0.06-0.10 (world) "
         "beside and up to 0.04 above the goal."},
        {2, "bad_reach",
         "Bad reach: first approaches a point 0.04-0.08 (world) beside and up to 0.03 above the goal, "
         "then fine-tunes to the goal."},
    };
    return s;
  }();
  return spec;
}

double NeedleReachEnv::pad_top_z() { return kTrayOrigin.z() + (0.0036 + 0.0026) * S; }

void NeedleReachEnv::build_scene(uint64_t seed) {
  arm_.reset();
  world_ = std::make_unique<BulletWorld>();
  scene::add_table(*world_);
  scene::add_tray(*world_, kTrayOrigin, /*with_pad=*/true);

  arm_ = std::make_unique<PsmArm>(*world_, psm::ArmSide::kPsm1, needle_reach_workspace(), PsmArm::RotationMode::kYaw);
  // Start at the workspace corner (x low, y high, z high), jaws pointing down, yaw 90 deg.
  const Workspace ws = needle_reach_workspace();
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = Vector3d(ws.low.x(), ws.high.y(), ws.high.z());
  start.linear() = psm::rotation_from_euler_xyz(-90 * psm::kDeg, 0, 90 * psm::kDeg);
  arm_->reset_to_pose(start);
  arm_->command_jaw(0.0);

  // Spawn noise is +-0.05 world, not scaled (SurRoL quirk kept for fidelity).
  Rng rng = Rng(seed).child("NeedleReach/scene");
  const double x = kTrayOrigin.x() + rng.uniform(-0.05, 0.05);
  const double y = kTrayOrigin.y() + rng.uniform(-0.05, 0.05);
  const double yaw = rng.uniform(-90 * psm::kDeg, 90 * psm::kDeg);
  Eigen::Isometry3d needle_base = Eigen::Isometry3d::Identity();
  needle_base.translation() = Vector3d(x, y, needle_reach_workspace().low.z() + 0.01);
  needle_base.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  needle_ = scene::add_needle(*world_, needle_base);
}

void NeedleReachEnv::simulate(int substeps) {
  for (int i = 0; i < substeps; ++i) {
    arm_->substep();
    world_->step();
  }
}

StepResult NeedleReachEnv::reset(uint64_t seed) {
  build_scene(seed);
  simulate(kSettleSubsteps);
  // Goal from the settled scene: 0.5 cm real above the needle apex.
  goal_ = needle_apex_position() + Vector3d(0, 0, 0.005 * S);
  return observe(state_is_finite());
}

StepResult NeedleReachEnv::step(const VecD& action) {
  DSP_DEMAND(world_ != nullptr, "NeedleReach: step() called before reset()");
  DSP_DEMAND(action.size() == kActDim, "NeedleReach expects an action of size " << kActDim << ", got " << action.size());
  double a[kActDim];
  // A NaN action cannot be simulated; end the episode as a non-finite failure.
  if (!clipped_action(action, a)) return observe(false);
  a[3] = 0.0;   // rotation disabled in this task
  a[4] = -1.0;  // block_gripper: jaws always closed
  arm_->apply_action(a);
  simulate(kSubstepsPerStep);
  return observe(state_is_finite());
}

bool NeedleReachEnv::state_is_finite() const {
  const btTransform& t = needle_.body->getWorldTransform();
  const btVector3& p = t.getOrigin();
  const btQuaternion q = t.getRotation();
  const btVector3& v = needle_.body->getLinearVelocity();
  const btVector3& w = needle_.body->getAngularVelocity();
  for (double value : {double(p.x()), double(p.y()), double(p.z()), double(q.x()), double(q.y()), double(q.z()),
                       double(q.w()), double(v.x()), double(v.y()), double(v.z()), double(w.x()), double(w.y()),
                       double(w.z())}) {
    if (!std::isfinite(value)) return false;
  }
  for (double value : arm_->joints()) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

StepResult NeedleReachEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(kObsDim);
  arm_->write_observation(r.observation.data());
  r.desired_goal = goal_;
  score_sparse(r, finite, [&] { return (tip_position() - goal_).norm() < kSuccessDistance; });
  return r;
}

std::unique_ptr<Expert> NeedleReachEnv::make_expert(int perturbation, Rng& rng) {
  DSP_DEMAND(world_ != nullptr, "NeedleReach: make_expert() called before reset()");
  std::vector<Vector3d> targets;
  switch (perturbation) {
    case 0:
      targets = {goal_};
      break;
    case 1:  // didnt_reach: end well outside the 0.025 success ball (0.06 - 0.015 stop radius > 0.025)
      targets = {goal_ + random_offset(rng, 0.06, 0.10, 0.04)};
      break;
    case 2:  // bad_reach: detour through the goal's vicinity first
      targets = {goal_ + random_offset(rng, 0.04, 0.08, 0.03), goal_};
      break;
    default:
      DSP_FAIL("NeedleReach has no perturbation " << perturbation
                                                  << "; known: 0 (clean), 1 (didnt_reach), 2 (bad_reach)");
  }
  return std::make_unique<NeedleReachExpert>(*this, std::move(targets));
}

std::vector<double> NeedleReachEnv::state_vector() const {
  DSP_DEMAND(world_ != nullptr, "NeedleReach: state_vector() called before reset()");
  std::vector<double> out;
  out.reserve(48);
  arm_->append_state(out);
  const btTransform& t = needle_.body->getWorldTransform();
  const btQuaternion q = t.getRotation();
  for (const btVector3& v : {t.getOrigin(), needle_.body->getLinearVelocity(), needle_.body->getAngularVelocity()}) {
    out.insert(out.end(), {double(v.x()), double(v.y()), double(v.z())});
  }
  out.insert(out.end(), {double(q.x()), double(q.y()), double(q.z()), double(q.w())});
  out.insert(out.end(), goal_.data(), goal_.data() + 3);
  return out;
}

Eigen::Vector3d NeedleReachEnv::tip_position() const { return arm().tip_position(); }

Eigen::Vector3d NeedleReachEnv::needle_com_position() const {
  DSP_DEMAND(needle_.body != nullptr, "NeedleReach: no needle before reset()");
  return from_bt(needle_.body->getWorldTransform().getOrigin());
}

Eigen::Vector3d NeedleReachEnv::needle_apex_position() const {
  DSP_DEMAND(needle_.body != nullptr, "NeedleReach: no needle before reset()");
  return needle_.waypoint_pose(1).translation();
}

const PsmArm& NeedleReachEnv::arm() const {
  DSP_DEMAND(arm_ != nullptr, "NeedleReach: no arm before reset()");
  return *arm_;
}

std::unique_ptr<Env> make_needle_reach() { return std::make_unique<NeedleReachEnv>(); }

}  // namespace dspbench
