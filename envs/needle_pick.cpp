#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Vector3d;
constexpr double S = psm::kScaling;
const Vector3d kTrayOrigin = Vector3d(0.55, 0, 0.6751) * S;

}  // namespace

const TaskSpec& NeedlePickEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "NeedlePick";
    s.arm = "PSM";
    s.description =
        "Single PSM grasps a needle lying on a tray pad at its apex and lifts the apex to a goal in the air; "
        "success when the apex is within 0.025 (world) of the goal.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "double_grasp",
         "Requires two attempts: first closes 0.02-0.03 (world) above the needle on nothing, reopens, then "
         "descends and grasps as the clean expert."},
        {2, "didnt_grasp",
         "Fails to grip: the jaws close 0.02-0.03 above the needle and the arm carries on to the goal empty."},
        {3, "wrong_goal",
         "Grasps correctly but carries the needle to a point 0.06-0.10 (world) beside the goal."},
    };
    return s;
  }();
  return spec;
}

Eigen::Vector3d NeedlePickEnv::start_position() const { return Vector3d(2.5, 0.25, 3.601); }

btRigidBody* NeedlePickEnv::build_objects(Rng& rng) {
  scene::add_table(*world_);
  scene::add_tray(*world_, kTrayOrigin, /*with_pad=*/true);
  // Spawn as NeedleReach: +-0.05 world xy noise (unscaled SurRoL quirk), yaw U(-90, 90) deg.
  const double x = kTrayOrigin.x() + rng.uniform(-0.05, 0.05);
  const double y = kTrayOrigin.y() + rng.uniform(-0.05, 0.05);
  const double yaw = rng.uniform(-90 * psm::kDeg, 90 * psm::kDeg);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Vector3d(x, y, 3.426 + 0.01);
  base.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  needle_ = scene::add_needle(*world_, base);
  return needle_.body;
}

void NeedlePickEnv::sample_goal(Rng& rng) {
  goal_ = Vector3d(2.75 + 0.01 * S * rng.normal(), 0.01 * S * rng.normal(), 3.776 - 0.2);
  z0_ = waypoint_link_pose().translation().z();
  yaw_target_ = aligned_yaw(psm::euler_xyz(needle_.base_pose().linear()).z());
}

bool NeedlePickEnv::task_success() const { return (achieved_goal() - goal_).norm() < 0.005 * S; }

bool NeedlePickEnv::task_lifted() const { return waypoint_link_pose().translation().z() > z0_ + 0.005 * S; }

OracleParams NeedlePickEnv::oracle_params() const {
  OracleParams p;
  p.gain = 0.4;
  p.tolerance = 1e-4;
  p.rotate = true;
  p.yaw_tolerance = 0.01;
  p.default_jaw = -0.5;
  return p;
}

std::vector<GraspWaypoint> NeedlePickEnv::clean_waypoints() const {
  std::vector<GraspWaypoint> out = grasp_from_above(waypoint_link_pose().translation(), z0_);
  out.push_back({carry_point(goal_), -0.5});
  return out;
}

std::vector<GraspWaypoint> NeedlePickEnv::perturbed_waypoints(int perturbation, Rng& rng) const {
  return pick_and_carry_variant("NeedlePick", clean_waypoints(), perturbation, /*grasp=*/1, /*carry=*/3, goal_, rng);
}

std::unique_ptr<Env> make_needle_pick() { return std::make_unique<NeedlePickEnv>(); }

}  // namespace dspbench
