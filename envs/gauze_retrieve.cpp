#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Vector3d;
constexpr double S = psm::kScaling;
const Vector3d kTrayOrigin = Vector3d(0.55, 0, 0.6781) * S;
// Collision box 4 x 2 x 3 mm unscaled (the visual mesh is larger), 0.05 kg.
const Vector3d kGauzeSize = Vector3d(0.004, 0.002, 0.003) * S;
constexpr double kGauzeMass = 0.05;

}  // namespace

const TaskSpec& GauzeRetrieveEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "GauzeRetrieve";
    s.arm = "PSM";
    s.description =
        "Single PSM picks a piece of gauze off the tray floor and carries it to a goal in the air; success when "
        "the gauze is within 0.025 (world) of the goal.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "double_grasp",
         "Requires two attempts: first closes 0.02-0.03 (world) above the gauze on nothing, reopens, then "
         "descends and grasps as the clean expert."},
        {2, "didnt_grasp",
         "Fails to acquire the gauze: the jaws close 0.02-0.03 above it and the arm continues the remaining "
         "movement empty."},
        {3, "wrong_goal", "Retrieves the gauze but carries it to a point 0.06-0.10 (world) beside the goal."},
    };
    return s;
  }();
  return spec;
}

double GauzeRetrieveEnv::floor_top_z() { return kTrayOrigin.z() + 0.000362 * S; }

Eigen::Vector3d GauzeRetrieveEnv::start_position() const { return Vector3d(2.5, 0.25, 3.601); }

btRigidBody* GauzeRetrieveEnv::build_objects(Rng& rng) {
  scene::add_table(*world_);
  scene::add_tray(*world_, kTrayOrigin, /*with_pad=*/false);
  const double x = kTrayOrigin.x() + rng.uniform(-0.05, 0.05);
  const double y = kTrayOrigin.y() + rng.uniform(-0.05, 0.05);
  btCollisionShape* box = world_->own(std::make_unique<btBoxShape>(to_bt(Vector3d(kGauzeSize / 2))));
  btRigidBody* gauze =
      world_->add_dynamic(box, kGauzeMass, btTransform(btQuaternion::getIdentity(), to_bt(Vector3d(x, y, 3.436))), 1.0);
  gauze->setRollingFriction(0);
  return gauze;
}

void GauzeRetrieveEnv::sample_goal(Rng& rng) {
  // sigma 0.02 * S, not clipped (SurRoL).
  goal_ = Vector3d(2.75 + 0.02 * S * rng.normal(), 0.02 * S * rng.normal(), 3.776 - 0.15);
  z0_ = object_pose().translation().z();
}

bool GauzeRetrieveEnv::task_success() const { return (achieved_goal() - goal_).norm() < 0.005 * S; }

bool GauzeRetrieveEnv::task_lifted() const { return object_pose().translation().z() > z0_ + 0.0025 * S; }

OracleParams GauzeRetrieveEnv::oracle_params() const {
  OracleParams p;
  p.gain = 0.6;
  p.tolerance = 1e-4;
  p.rotate = false;
  p.default_jaw = -0.5;
  return p;
}

std::vector<GraspWaypoint> GauzeRetrieveEnv::clean_waypoints() const {
  std::vector<GraspWaypoint> out = grasp_from_above(object_pose().translation(), z0_);
  out.push_back({out.front().position, -0.5});  // lift back to the approach height before carrying
  out.push_back({carry_point(goal_), -0.5});
  return out;
}

std::vector<GraspWaypoint> GauzeRetrieveEnv::perturbed_waypoints(int perturbation, Rng& rng) const {
  return pick_and_carry_variant("GauzeRetrieve", clean_waypoints(), perturbation, /*grasp=*/1, /*carry=*/4, goal_, rng);
}

std::unique_ptr<Env> make_gauze_retrieve() { return std::make_unique<GauzeRetrieveEnv>(); }

}  // namespace dspbench
