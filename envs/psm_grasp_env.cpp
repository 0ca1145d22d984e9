#include "envs/psm_grasp_env.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/psm_kinematics.hpp"
#include "envs/waypoint_expert.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr double S = psm::kScaling;

// SurRoL's base-class workspace (the four single-arm tasks never read their own), EEF = tip + 1.02 cm.
Workspace base_workspace() {
  return {Vector3d(0.50, -0.05, 0.675 + 0.0102) * S, Vector3d(0.60, 0.05, 0.745 + 0.0102) * S};
}

// Runs one waypoint list with the §3.7 law.
class WaypointOracle {
 public:
  WaypointOracle(std::vector<GraspWaypoint> waypoints, const OracleParams& params, double yaw_target)
      : waypoints_(std::move(waypoints)), params_(params), yaw_target_(yaw_target) {}

  VecD act(const Vector3d& eef, double eef_yaw) {
    VecD a = VecD::Zero(PsmGraspEnv::kActDim);
    if (next_ >= waypoints_.size()) {
      a[4] = params_.default_jaw;
      return a;
    }
    const GraspWaypoint& wp = waypoints_[next_];
    const Vector3d e = wp.position - eef;
    a.head<3>() = waypoint_velocity(e, params_.gain);
    bool done = e.norm() / S < params_.tolerance;
    if (params_.rotate) {
      // Raw radians, not wrapped (SurRoL quirk 3).
      const double dyaw = yaw_target_ - eef_yaw;
      a[3] = std::clamp(dyaw, -0.4, 0.4);
      done = done && std::abs(dyaw) < params_.yaw_tolerance;
    }
    a[4] = wp.jaw;
    if (done) ++next_;  // finished after producing this action
    return a;
  }
  int next() const { return static_cast<int>(next_); }

 private:
  std::vector<GraspWaypoint> waypoints_;
  OracleParams params_;
  double yaw_target_;
  size_t next_ = 0;
};

}  // namespace

Eigen::Vector3d random_planar_offset(Rng& rng, double lo, double hi) {
  const double angle = rng.uniform(-psm::kPi, psm::kPi);
  const double length = rng.uniform(lo, hi);
  return Vector3d(length * std::cos(angle), length * std::sin(angle), 0.0);
}

Eigen::Vector3d offset_in_workspace(const Eigen::Vector3d& target, Rng& rng, double lo, double hi) {
  return offset_in_workspace(target, base_workspace(), rng, lo, hi);
}

Eigen::Vector3d offset_in_workspace(const Eigen::Vector3d& target, const Workspace& ws, Rng& rng, double lo,
                                    double hi) {
  const Vector3d offset = random_planar_offset(rng, lo, hi);
  Vector3d out = target + offset;
  for (int i = 0; i < 2; ++i) {
    if (out[i] < ws.low[i] || out[i] > ws.high[i]) out[i] = target[i] - offset[i];
  }
  return out;
}

std::vector<GraspWaypoint> with_double_grasp(const std::vector<GraspWaypoint>& clean, size_t grasp, Rng& rng) {
  DSP_DEMAND(grasp + 1 < clean.size(), "double_grasp: no grasp waypoint " << grasp);
  const double rise = rng.uniform(0.02, 0.03);
  GraspWaypoint miss = clean[grasp];
  miss.position.z() += rise;
  std::vector<GraspWaypoint> out(clean.begin(), clean.begin() + grasp);
  GraspWaypoint close = miss;
  close.jaw = clean[grasp + 1].jaw;
  out.insert(out.end(), {miss, close, miss});  // descend too little, close on nothing, reopen
  out.insert(out.end(), clean.begin() + grasp, clean.end());
  return out;
}

std::vector<GraspWaypoint> with_missed_grasp(const std::vector<GraspWaypoint>& clean, size_t grasp, Rng& rng) {
  DSP_DEMAND(grasp + 1 < clean.size(), "didnt_grasp: no grasp waypoint " << grasp);
  const double rise = rng.uniform(0.02, 0.03);
  std::vector<GraspWaypoint> out = clean;
  out[grasp].position.z() += rise;
  out[grasp + 1].position.z() += rise;
  return out;
}

PsmGraspEnv::~PsmGraspEnv() { destroy(); }

void PsmGraspEnv::destroy() {
  grip_.clear();
  arm_.reset();
  world_.reset();
  object_ = nullptr;
  activated_ = false;
  closing_ = false;
  stall_angle_ = 0.0;
}

const PsmArm& PsmGraspEnv::arm() const {
  DSP_DEMAND(arm_ != nullptr, task_name() << ": no arm before reset()");
  return *arm_;
}

Eigen::Isometry3d PsmGraspEnv::object_pose() const {
  DSP_DEMAND(object_ != nullptr, task_name() << ": no object before reset()");
  return from_bt(object_->getWorldTransform());
}

StepResult PsmGraspEnv::reset(uint64_t seed) {
  destroy();
  world_ = std::make_unique<BulletWorld>();
  arm_ = std::make_unique<PsmArm>(*world_, psm::ArmSide::kPsm1, base_workspace(), PsmArm::RotationMode::kYaw);
  Isometry3d start = Isometry3d::Identity();
  start.translation() = start_position();
  start.linear() = psm::rotation_from_euler_xyz(-90 * psm::kDeg, 0, 90 * psm::kDeg);
  arm_->reset_to_pose(start);
  arm_->command_jaw(0.0);
  start_yaw_ = 90 * psm::kDeg;

  grip_.begin(*world_);
  grip_.add_arm(*arm_, world_->own(std::make_unique<btSphereShape>(btScalar(0.001))));

  Rng rng = Rng(seed).child(std::string(task_name()) + "/scene");
  object_ = build_objects(rng);
  grip_.set_object(object_);
  // A resting object may sleep (as in PyBullet); kinematic jaw contacts wake it, and attach,
  // release and teleports wake it explicitly.
  simulate(kSettleSubsteps);
  sample_goal(rng);
  return observe(state_is_finite());
}

void PsmGraspEnv::jaw_stall() {
  // Emulates the 2 N jaw motor: a closing jaw stops where both jaws touch the object.
  if (closing_ && grip_.touches(0, PsmArm::kJaw1, 0.0) && grip_.touches(0, PsmArm::kJaw2, 0.0)) {
    stall_angle_ = arm_->jaw_angle();
    arm_->command_jaw(stall_angle_);
    // Activate at once: a kinematic jaw kicks the light object away within a few substeps, so
    // the grasp cannot wait for the next step's contact test as SurRoL's does.
    if (!activated_) {
      activated_ = true;
      grip_.attach(0);
    }
  }
}

void PsmGraspEnv::simulate(int substeps) {
  for (int i = 0; i < substeps; ++i) {
    arm_->substep();
    grip_.move_proxies(false);
    world_->step();
    jaw_stall();
  }
}

void PsmGraspEnv::settle(int substeps) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": settle() called before reset()");
  simulate(substeps);
}

void PsmGraspEnv::release() {
  grip_.release();
  activated_ = false;
}

StepResult PsmGraspEnv::step(const VecD& action) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": step() called before reset()");
  DSP_DEMAND(action.size() == kActDim, task_name() << " expects an action of size " << kActDim << ", got " << action.size());
  double a[kActDim];
  if (!clipped_action(action, a)) return observe(false);
  if (!rotation_enabled()) a[3] = 0.0;
  // _set_action: grasp activation from the previous step's contacts, or release.
  if (a[4] < 0) {
    if (!activated_ && grip_.touches(0, PsmArm::kJaw1, kTouchSlack) && grip_.touches(0, PsmArm::kJaw2, kTouchSlack)) {
      activated_ = true;
      grip_.attach(0);  // see the header: attached at activation, not at the lift condition
    }
  } else if (activated_) {
    release();
  }
  arm_->apply_action(a);
  closing_ = a[4] < 0;
  // A held object keeps the jaws at the angle where they stalled on it.
  if (grip_.attached() && closing_) arm_->command_jaw(stall_angle_);
  grip_.move_proxies(false);
  simulate(kSubstepsPerStep);
  // SurRoL's _step_callback auto-release (neither jaw touches the object) has no counterpart: the
  // held object does not collide with the arm (see the header) and cannot slip.
  return observe(state_is_finite());
}

bool PsmGraspEnv::lifted() const { return task_lifted(); }

bool PsmGraspEnv::success() const { return task_success(); }

void PsmGraspEnv::set_object_pose(const Eigen::Isometry3d& com_pose) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": set_object_pose() called before reset()");
  release();
  place_body_at_rest(*object_, to_bt(com_pose));
}

double PsmGraspEnv::aligned_yaw(double object_yaw) const { return psm::aligned_yaw(object_yaw, start_yaw_); }

bool PsmGraspEnv::state_is_finite() const {
  if (!body_state_finite(*object_)) return false;
  for (double value : arm_->joints()) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

StepResult PsmGraspEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(kObsDim);
  double* o = r.observation.data();
  arm_->write_observation(o);
  const Vector3d object = object_pose().translation();
  const Vector3d eef = arm_->eef_position();
  const Isometry3d wp = waypoint_link_pose();
  const Vector3d euler = psm::euler_xyz(wp.linear());
  for (int i = 0; i < 3; ++i) {
    o[7 + i] = object[i];
    o[10 + i] = object[i] - eef[i];
    o[13 + i] = wp.translation()[i];
    o[16 + i] = euler[i];
  }
  r.desired_goal = goal_;
  score_sparse(r, finite, [&] { return task_success(); });
  return r;
}

std::unique_ptr<Expert> PsmGraspEnv::make_expert(int perturbation, Rng& rng) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": make_expert() called before reset()");
  const OracleParams params = oracle_params();
  auto sense = [this] {
    const Vector3d eef = arm().eef_position();
    const double yaw = psm::euler_xyz(arm().eef_pose().linear()).z();
    return std::make_tuple(eef, yaw);
  };
  return shadowed_expert<WaypointOracle>(
      perturbation, sense, [&] { return WaypointOracle(clean_waypoints(), params, yaw_target()); },
      [&] { return WaypointOracle(perturbed_waypoints(perturbation, rng), params, yaw_target()); });
}

std::vector<double> PsmGraspEnv::state_vector() const {
  DSP_DEMAND(world_ != nullptr, task_name() << ": state_vector() called before reset()");
  std::vector<double> out;
  out.reserve(48);
  arm_->append_state(out);
  append_body_state(*object_, out);
  out.insert(out.end(), goal_.data(), goal_.data() + 3);
  out.push_back(activated_ ? 1.0 : 0.0);
  out.push_back(grip_.attached() ? 1.0 : 0.0);
  out.push_back(stall_angle_);
  return out;
}

std::vector<GraspWaypoint> grasp_from_above(const Eigen::Vector3d& at, double z0) {
  const double above = z0 + (-0.0007 + 0.0102 + 0.005) * S;
  const double grasp = z0 + (-0.0007 + 0.0102) * S;
  return {
      {Vector3d(at.x(), at.y(), above), 0.5},
      {Vector3d(at.x(), at.y(), grasp), 0.5},
      {Vector3d(at.x(), at.y(), grasp), -0.5},
  };
}

Eigen::Vector3d carry_point(const Eigen::Vector3d& goal) { return goal + Vector3d(0, 0, 0.0102 * S); }

std::vector<GraspWaypoint> pick_and_carry_variant(const std::string& task, std::vector<GraspWaypoint> clean,
                                                  int perturbation, size_t grasp, size_t carry,
                                                  const Eigen::Vector3d& goal, Rng& rng) {
  switch (perturbation) {
    case 1:
      return with_double_grasp(clean, grasp, rng);
    case 2:
      return with_missed_grasp(clean, grasp, rng);
    case 3:
      clean[carry].position = carry_point(offset_in_workspace(goal, rng, 0.06, 0.10));
      return clean;
    default:
      DSP_FAIL(task << " has no perturbation " << perturbation
                    << "; known: 0 (clean), 1 (double_grasp), 2 (didnt_grasp), 3 (wrong_goal)");
  }
}

}  // namespace dspbench
