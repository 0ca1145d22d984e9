#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/bipsm_tasks.hpp"
#include "envs/psm_grasp_env.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double S = psm::kScaling;
constexpr double kDeg = psm::kDeg;

// Where the needle waits while PSM1 moves to its grasp pose (SurRoL parks it at (0, 0, 0.05)).
const Vector3d kParking(0.0, 0.0, 0.05);

constexpr double kTargetPitch = -30 * kDeg;
constexpr double kOpenJaw = 0.8;  // SurRoL's jaw action magnitude in this task

Eigen::Matrix3d tip_rotation(int arm) {
  return psm::rotation_from_euler_xyz(90 * kDeg, (arm == 0 ? -30 : -150) * kDeg, 90 * kDeg);
}

Isometry3d pose(const Vector3d& position, const Eigen::Matrix3d& rotation) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = rotation;
  t.translation() = position;
  return t;
}

}  // namespace

const TaskSpec& NeedleRegraspEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "NeedleRegrasp";
    s.arm = "Bi-PSM";
    s.description =
        "PSM1 starts holding a needle at one end of its arc; PSM2 takes it over at the other end (hand-over) and "
        "carries that point to a goal; success when needle link 4 is within 0.025 (world) of the goal. Pitch mode.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "bad_transfer",
         "Poorly coordinated exchange: both arms first meet at a spot 0.04-0.07 (world) above or below the hand-over "
         "point with the jaw pitch 20-30 deg off, then re-coordinate and hand over as the clean expert."},
        {2, "didnt_grasp",
         "Failed hand-over: PSM2's approach stops 0.025-0.035 (world) short of the needle, its jaws close on nothing, "
         "PSM1 still lets go and both arms perform the remaining movements."},
        {3, "wrong_goal",
         "Regrasps correctly but PSM2 carries the needle to a point 0.06-0.10 (world) beside the goal."},
    };
    return s;
  }();
  return spec;
}

Workspace NeedleRegraspEnv::workspace_of(int index) {
  const double y_low = index == 0 ? 0.01 : -0.08;
  const double y_high = index == 0 ? 0.08 : -0.01;
  return {Vector3d(0.55, y_low, 0.695 + 0.0102) * S, Vector3d(0.60, y_high, 0.745 + 0.0102) * S};
}

Eigen::Isometry3d NeedleRegraspEnv::start_pose(int index) const {
  const Workspace ws = workspace_of(index);
  return pose((ws.low + ws.high) / 2, psm::rotation_from_euler_xyz(0, -90 * kDeg, -90 * kDeg));
}

Eigen::Isometry3d NeedleRegraspEnv::waypoint_link_pose(int index) const {
  DSP_DEMAND(index == 0 || index == 1, "NeedleRegrasp: waypoint index " << index << " is not 0 or 1");
  return needle_.waypoint_pose(index == 0 ? 4 : 5);
}

btRigidBody* NeedleRegraspEnv::build_objects(Rng&) {
  scene::add_table(*world_);
  needle_ = scene::add_needle(*world_, pose(kParking, Eigen::Matrix3d::Identity()));
  return needle_.body;
}

void NeedleRegraspEnv::prepare(Rng& rng) {
  // SurRoL's setup loop: place the needle in the middle third of PSM1's workspace, bring PSM1's
  // open jaws around its link 5, pin the needle, close, unpin, and keep it if PSM1 holds it.
  const Workspace ws = workspace_of(0);
  const Vector3d span = (ws.high - ws.low) / 3;
  btRigidBody* body = needle_.body;
  auto place = [&](const Isometry3d& com, bool simulated) {
    const btTransform t = to_bt(com);
    body->setWorldTransform(t);
    body->setInterpolationWorldTransform(t);
    body->getMotionState()->setWorldTransform(t);
    body->setLinearVelocity(btVector3(0, 0, 0));
    body->setAngularVelocity(btVector3(0, 0, 0));
    // Parked, the needle is left out of the dynamics (there is no ground to catch it).
    body->forceActivationState(simulated ? ACTIVE_TAG : DISABLE_SIMULATION);
    if (simulated) body->activate(true);
  };
  for (setup_attempts_ = 1; setup_attempts_ <= kMaxSetupAttempts; ++setup_attempts_) {
    place(pose(kParking, Eigen::Matrix3d::Identity()), false);
    open_jaw(0, 80 * kDeg);
    simulate(120);
    Vector3d position;
    for (int i = 0; i < 3; ++i) position[i] = rng.uniform(ws.low[i] + span[i], ws.high[i] - span[i]);
    const double pitch = rng.uniform(-105 * kDeg, -75 * kDeg);
    const Isometry3d needle_pose = pose(position, psm::rotation_from_euler_xyz(-90 * kDeg, pitch, 90 * kDeg));
    place(needle_pose, false);
    const Isometry3d link5 = needle_.waypoint_pose(5);
    place(pose(kParking, Eigen::Matrix3d::Identity()), false);
    const double link5_pitch = psm::euler_xyz(link5.linear()).y();
    const Isometry3d tip = pose(link5.translation() + Vector3d(0.0015 * S, 0, 0),
                                psm::rotation_from_euler_xyz(90 * kDeg, -90 * kDeg - link5_pitch, 90 * kDeg));
    if (!arms_[0]->command_pose(eef_pose_from_tip(tip))) continue;
    simulate(240);
    place(needle_pose, true);
    btFixedConstraint pin(*body, btTypedConstraint::getFixedBody(), btTransform::getIdentity(), to_bt(needle_pose));
    world_->world().addConstraint(&pin, true);
    close_jaw(0);
    simulate(120);
    world_->world().removeConstraint(&pin);
    simulate(240);
    if (holder() == 0) return;
  }
  DSP_FAIL("NeedleRegrasp: PSM1 failed to grasp the needle in " << kMaxSetupAttempts << " setup attempts");
}

void NeedleRegraspEnv::sample_goal(Rng& rng) {
  const Workspace ws = workspace_of(1);
  // SurRoL clips the goal to the workspace but discards the result (quirk 4): not clipped.
  goal_ = (ws.low + ws.high) / 2;
  for (int i = 0; i < 3; ++i) goal_[i] += 0.005 * S * rng.normal();
}

bool NeedleRegraspEnv::task_success() const { return (achieved_goal() - goal_).norm() < 0.005 * S; }

BiOracleParams NeedleRegraspEnv::oracle_params() const {
  BiOracleParams p;
  p.gain = 0.5;
  p.tolerance = 1e-4;
  p.rotation_unit = 15 * kDeg;
  p.rotation_tolerance = 2.0;  // SurRoL's pitch test |term| < 2 on a term clipped to 1: always true
  p.default_jaw = {kOpenJaw, -kOpenJaw};
  return p;
}

std::vector<BiWaypoint> NeedleRegraspEnv::clean_waypoints() const {
  const Vector3d a = waypoint_link_pose(1).translation();
  const double d = (waypoint_link_pose(1).translation() - waypoint_link_pose(0).translation()).norm();
  auto wp = [&](const Vector3d& tip1, double jaw1, const Vector3d& tip2, double jaw2) {
    BiWaypoint w;
    w.position = {eef_from_tip(tip1, tip_rotation(0)), eef_from_tip(tip2, tip_rotation(1))};
    w.rotation = {kTargetPitch, kTargetPitch};
    w.jaw = {jaw1, jaw2};
    return w;
  };
  const double o = kOpenJaw, c = -kOpenJaw;
  const Vector3d hand1(a.x(), d / 2, a.z());
  const Vector3d hand2(a.x() + 0.002 * S, -d / 2, a.z());
  const Vector3d away1(a.x() - 0.005 * S, d / 2 + 0.01 * S, a.z());
  const Vector3d away2(a.x() + 0.005 * S, -d / 2, a.z());
  return {
      wp(Vector3d(a.x() + 0.002 * S, d / 2, a.z()), c, Vector3d(a.x() - 0.002 * S, -d / 2, a.z()), o),  // to the middle
      wp(hand1, c, hand2, o),                                                                            // PSM2 approach
      wp(hand1, c, hand2, c),                                                                            // PSM2 grasp
      wp(hand1, o, hand2, c),                                                                            // PSM1 release
      wp(away1, o, away2, c),                                                                            // PSM1 moves off
      wp(away1, o, goal_, c),                                                                            // place
  };
}

std::vector<BiWaypoint> NeedleRegraspEnv::perturbed_waypoints(int perturbation, Rng& rng) const {
  std::vector<BiWaypoint> w = clean_waypoints();
  switch (perturbation) {
    case 1: {
      // Both arms keep their relative placement but meet off the hand-over point, in a tilted pose.
      const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
      double dz = sign * rng.uniform(0.04, 0.07);
      const double tilt = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(20 * kDeg, 30 * kDeg);
      // Mirrored back when it would leave the (shared) z range of the workspaces.
      const Workspace ws = workspace_of(0);
      const double z = w[0].position[0].z() + dz;
      if (z < ws.low.z() || z > ws.high.z()) dz = -dz;
      BiWaypoint awkward = w[0];
      for (int i = 0; i < 2; ++i) {
        awkward.position[i].z() += dz;
        awkward.rotation[i] += tilt;
      }
      w.insert(w.begin(), awkward);
      return w;
    }
    case 2: {
      const double short_by = rng.uniform(0.025, 0.035);
      for (size_t k = 1; k <= 3; ++k) w[k].position[1].x() -= short_by;
      return w;
    }
    case 3:
      w[5].position[1] = offset_in_workspace(w[5].position[1], workspace_of(1), rng, 0.06, 0.10);
      return w;
    default:
      DSP_FAIL("NeedleRegrasp has no perturbation "
                   << perturbation << "; known: 0 (clean), 1 (bad_transfer), 2 (didnt_grasp), 3 (wrong_goal)");
  }
}

std::unique_ptr<Env> make_needle_regrasp() { return std::make_unique<NeedleRegraspEnv>(); }

}  // namespace dspbench
