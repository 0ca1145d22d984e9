#include "envs/bipsm_env.hpp"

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

// Link 5 -> link 8 (tip): a fixed URDF joint, so any joint values give it.
const Isometry3d& tip_in_eef() {
  static const Isometry3d t = [] {
    const psm::LinkPoses links = psm::urdf_link_poses(Isometry3d::Identity(), psm::Joints{}, 0.0, 0.0);
    return Isometry3d(links.eef.inverse() * links.tip);
  }();
  return t;
}

// Runs one two-arm waypoint list with the §3.7 law; a waypoint is finished when both arms are
// within tolerance (SurRoL's joint test).
class BiWaypointOracle {
 public:
  BiWaypointOracle(std::vector<BiWaypoint> waypoints, const BiOracleParams& params)
      : waypoints_(std::move(waypoints)), params_(params) {}

  VecD act(const std::array<Vector3d, 2>& eef, const std::array<double, 2>& angle) {
    VecD a = VecD::Zero(BiPsmEnv::kActDim);
    if (next_ >= waypoints_.size()) {
      a[4] = params_.default_jaw[0];
      a[9] = params_.default_jaw[1];
      return a;
    }
    const BiWaypoint& wp = waypoints_[next_];
    bool done = true;
    for (int i = 0; i < 2; ++i) {
      const Vector3d e = wp.position[i] - eef[i];
      a.segment<3>(5 * i) = waypoint_velocity(e, params_.gain);
      // Raw difference, not wrapped (SurRoL quirk 3).
      const double r = std::clamp((wp.rotation[i] - angle[i]) / params_.rotation_unit, -1.0, 1.0);
      a[5 * i + 3] = r;
      a[5 * i + 4] = wp.jaw[i];
      done = done && e.norm() / S < params_.tolerance && std::abs(r) < params_.rotation_tolerance;
    }
    if (done) ++next_;  // finished after producing this action
    return a;
  }
  int next() const { return static_cast<int>(next_); }

 private:
  std::vector<BiWaypoint> waypoints_;
  BiOracleParams params_;
  size_t next_ = 0;
};

}  // namespace

Eigen::Vector3d eef_from_tip(const Eigen::Vector3d& tip_position, const Eigen::Matrix3d& tip_rotation) {
  Isometry3d tip = Isometry3d::Identity();
  tip.linear() = tip_rotation;
  tip.translation() = tip_position;
  return eef_pose_from_tip(tip).translation();
}

Eigen::Isometry3d eef_pose_from_tip(const Eigen::Isometry3d& tip_pose) { return tip_pose * tip_in_eef().inverse(); }

BiPsmEnv::~BiPsmEnv() { destroy(); }

void BiPsmEnv::destroy() {
  grip_.clear();
  for (auto& arm : arms_) arm.reset();
  world_.reset();
  object_ = nullptr;
  closing_ = {false, false};
  stalled_ = {false, false};
  stall_angle_ = {0.0, 0.0};
}

const PsmArm& BiPsmEnv::arm(int index) const {
  DSP_DEMAND(index == 0 || index == 1, task_name() << ": arm index " << index << " is not 0 (PSM1) or 1 (PSM2)");
  DSP_DEMAND(arms_[index] != nullptr, task_name() << ": no arm before reset()");
  return *arms_[index];
}

Eigen::Isometry3d BiPsmEnv::object_pose() const {
  DSP_DEMAND(object_ != nullptr, task_name() << ": no object before reset()");
  return from_bt(object_->getWorldTransform());
}

StepResult BiPsmEnv::reset(uint64_t seed) {
  destroy();
  world_ = std::make_unique<BulletWorld>();
  const psm::ArmSide sides[2] = {psm::ArmSide::kPsm1, psm::ArmSide::kPsm2};
  btCollisionShape* dot = world_->own(std::make_unique<btSphereShape>(btScalar(0.001)));
  grip_.begin(*world_);
  for (int i = 0; i < 2; ++i) {
    arms_[i] = std::make_unique<PsmArm>(*world_, sides[i], workspace(i), rotation_mode());
    arms_[i]->reset_to_pose(start_pose(i));
    arms_[i]->command_jaw(0.0);
    start_yaw_[i] = psm::euler_xyz(arms_[i]->eef_pose().linear()).z();
    grip_.add_arm(*arms_[i], dot);
  }
  Rng rng = Rng(seed).child(std::string(task_name()) + "/scene");
  object_ = build_objects(rng);
  grip_.set_object(object_);
  prepare(rng);
  simulate(kSettleSubsteps);
  sample_goal(rng);
  return observe(state_is_finite());
}

bool BiPsmEnv::jaw_touches_object(int index) const {
  DSP_DEMAND(world_ != nullptr, task_name() << ": jaw_touches_object() called before reset()");
  DSP_DEMAND(index == 0 || index == 1, task_name() << ": arm index " << index << " is not 0 (PSM1) or 1 (PSM2)");
  // The holder's links do not collide with the object (see the header): it holds it by definition.
  if (grip_.holder() == index) return true;
  return grip_.touches(index, PsmArm::kJaw1, kTouchSlack) || grip_.touches(index, PsmArm::kJaw2, kTouchSlack);
}

void BiPsmEnv::jaw_stall() {
  for (int i = 0; i < 2; ++i) {
    // The holder's jaws no longer collide with the object and stay at their stall angle.
    if (!closing_[i] || grip_.holder() == i) continue;
    const bool jaw1 = grip_.touches(i, PsmArm::kJaw1, 0.0);
    const bool jaw2 = grip_.touches(i, PsmArm::kJaw2, 0.0);
    if (grip_.holder() != PsmGrip::kNobody) {
      // The other arm holds the object rigidly: a kinematic jaw cannot push it aside as it pushes a
      // free object, so the receiver's jaws stall at their first contact (the 2 N motor stalls too)
      // instead of closing into it.
      if ((jaw1 || jaw2) && !stalled_[i]) stall(i);
      continue;
    }
    if (jaw1 && jaw2) {
      stall(i);
      // Activate at once (a kinematic jaw would kick the light object away).
      attach(i);
    } else if (stalled_[i]) {
      if (grip_.touches(i, PsmArm::kJaw1, kTouchSlack) || grip_.touches(i, PsmArm::kJaw2, kTouchSlack)) {
        // Hand-over: the receiver resting on the object takes it over at the first substep after the
        // giver let go (see the header).
        attach(i);
      } else {
        stalled_[i] = false;
        arms_[i]->command_jaw(0.0);
      }
    }
  }
}

void BiPsmEnv::stall(int index) {
  stalled_[index] = true;
  stall_angle_[index] = arms_[index]->jaw_angle();
  arms_[index]->command_jaw(stall_angle_[index]);
}

void BiPsmEnv::simulate(int substeps) {
  for (int s = 0; s < substeps; ++s) {
    for (auto& arm : arms_) arm->substep();
    grip_.move_proxies(false);
    world_->step();
    jaw_stall();
  }
}

void BiPsmEnv::settle(int substeps) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": settle() called before reset()");
  simulate(substeps);
}

void BiPsmEnv::open_jaw(int index, double angle) {
  if (grip_.holder() == index) release();
  closing_[index] = false;
  stalled_[index] = false;
  arms_[index]->command_jaw(angle);
}

void BiPsmEnv::close_jaw(int index) {
  closing_[index] = true;
  if (grip_.holder() != index) arms_[index]->command_jaw(0.0);
}

void BiPsmEnv::attach(int index) {
  if (!stalled_[index]) {
    // Activated from contacts within the slack before the jaws stalled: hold them where they are.
    stalled_[index] = true;
    stall_angle_[index] = arms_[index]->jaw_angle();
  }
  grip_.attach(index);
}

void BiPsmEnv::release() {
  if (grip_.holder() != PsmGrip::kNobody) stalled_[grip_.holder()] = false;
  grip_.release();
}

StepResult BiPsmEnv::step(const VecD& action) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": step() called before reset()");
  DSP_DEMAND(action.size() == kActDim, task_name() << " expects an action of size " << kActDim << ", got " << action.size());
  double a[kActDim];
  if (!clipped_action(action, a)) return observe(false);
  // _set_action, PSM1 then PSM2: move, then grasp activation (previous step's contacts) or release.
  for (int i = 0; i < 2; ++i) {
    const double* arm_action = a + 5 * i;
    arms_[i]->apply_action(arm_action);
    closing_[i] = arm_action[4] < 0;
    if (closing_[i]) {
      const bool jaw1 = grip_.touches(i, PsmArm::kJaw1, kTouchSlack);
      const bool jaw2 = grip_.touches(i, PsmArm::kJaw2, kTouchSlack);
      // SurRoL's activation (both jaws touch), or the hand-over of a receiver resting on the object.
      if (grip_.holder() == PsmGrip::kNobody && ((jaw1 && jaw2) || (stalled_[i] && (jaw1 || jaw2)))) attach(i);
      // Jaws that stalled on the object (held or not) keep pressing at that angle, as the 2 N motor
      // does; re-closing from there each step would creep into the object.
      const bool resting = grip_.holder() == i || (stalled_[i] && (jaw1 || jaw2));
      if (resting) {
        arms_[i]->command_jaw(stall_angle_[i]);
      } else {
        stalled_[i] = false;
      }
    } else {
      if (grip_.holder() == i) release();
      stalled_[i] = false;
    }
  }
  grip_.move_proxies(false);
  simulate(kSubstepsPerStep);
  return observe(state_is_finite());
}

void BiPsmEnv::set_object_pose(const Eigen::Isometry3d& com_pose) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": set_object_pose() called before reset()");
  release();
  place_body_at_rest(*object_, to_bt(com_pose));
}

double BiPsmEnv::aligned_yaw(double object_yaw, int index) const { return psm::aligned_yaw(object_yaw, start_yaw_[index]); }

bool BiPsmEnv::state_is_finite() const {
  if (!body_state_finite(*object_)) return false;
  for (const auto& arm : arms_) {
    for (double value : arm->joints()) {
      if (!std::isfinite(value)) return false;
    }
  }
  return true;
}

StepResult BiPsmEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(kObsDim);
  double* o = r.observation.data();
  arms_[0]->write_observation(o);
  arms_[1]->write_observation(o + 7);
  const Vector3d object = object_pose().translation();
  for (int i = 0; i < 3; ++i) {
    o[14 + i] = object[i];
    o[17 + i] = object[i] - o[i];
    o[20 + i] = object[i] - o[7 + i];
  }
  for (int k = 0; k < 2; ++k) {
    const Isometry3d wp = waypoint_link_pose(k);
    const Vector3d euler = psm::euler_xyz(wp.linear());
    for (int i = 0; i < 3; ++i) {
      o[23 + 6 * k + i] = wp.translation()[i];
      o[26 + 6 * k + i] = euler[i];
    }
  }
  r.desired_goal = goal_;
  score_sparse(r, finite, [&] { return task_success(); });
  return r;
}

std::unique_ptr<Expert> BiPsmEnv::make_expert(int perturbation, Rng& rng) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": make_expert() called before reset()");
  const BiOracleParams params = oracle_params();
  const bool pitch = rotation_mode() == PsmArm::RotationMode::kPitch;
  auto sense = [this, pitch] {
    std::array<Vector3d, 2> eef;
    std::array<double, 2> angle;
    for (int i = 0; i < 2; ++i) {
      eef[i] = arm(i).eef_position();
      const Vector3d euler = psm::euler_xyz(arm(i).eef_pose().linear());
      angle[i] = pitch ? euler.y() : euler.z();
    }
    return std::make_tuple(eef, angle);
  };
  return shadowed_expert<BiWaypointOracle>(
      perturbation, sense, [&] { return BiWaypointOracle(clean_waypoints(), params); },
      [&] { return BiWaypointOracle(perturbed_waypoints(perturbation, rng), params); });
}

std::vector<double> BiPsmEnv::state_vector() const {
  DSP_DEMAND(world_ != nullptr, task_name() << ": state_vector() called before reset()");
  std::vector<double> out;
  out.reserve(80);
  for (const auto& arm : arms_) arm->append_state(out);
  append_body_state(*object_, out);
  out.insert(out.end(), goal_.data(), goal_.data() + 3);
  out.push_back(double(grip_.holder()));
  out.push_back(grip_.attached() ? 1.0 : 0.0);
  for (int i = 0; i < 2; ++i) {
    out.push_back(stalled_[i] ? 1.0 : 0.0);
    out.push_back(stall_angle_[i]);
  }
  return out;
}

}  // namespace dspbench
