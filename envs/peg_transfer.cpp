#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double S = psm::kScaling;

const Vector3d kBoardCentre = Vector3d(0.55, 0, 0.6861) * S;
const Vector3d kBoardSize = Vector3d(0.103, 0.154, 0.022) * S;
constexpr double kPegRadius = 0.001 * S;
constexpr double kPegLength = 0.028 * S;
constexpr double kBlockMass = 0.01;
// Peg link positions on the board, unscaled, relative to the board centre (§11).
constexpr double kPegXY[12][2] = {{-0.03, 0.043},      {-0.01, 0.043},      {0.01, 0.043},   {-0.03, 0.013},
                                  {-0.01, 0.013},      {0.01, 0.013},       {-0.033, -0.027}, {0.013, -0.027},
                                  {-0.0215, -0.007081}, {0.0015, -0.007081}, {-0.0215, -0.046919}, {0.0015, -0.046919}};

}  // namespace

const TaskSpec& PegTransferEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "PegTransfer";
    s.arm = "PSM";
    s.description =
        "Single PSM lifts a block off its peg and drops it over a goal peg; success when the block is within 0.025 "
        "(world) of the peg in xy and 0.02 in z, i.e. sits down on the peg.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "bad_drag",
         "Suboptimal transport: after lifting, the block is dragged through an added waypoint 0.08-0.15 (world) "
         "aside before going to the goal peg."},
        {2, "double_grasp",
         "Requires two attempts: first closes 0.02-0.03 (world) above the block wall on nothing, reopens, then "
         "descends and grasps as the clean expert."},
        {3, "miss_drop",
         "Fails to deploy the block at the target: releases it 0.045-0.07 (world) beside the goal peg."},
    };
    return s;
  }();
  return spec;
}

Eigen::Vector3d PegTransferEnv::peg_position(int index) {
  DSP_DEMAND(index >= 0 && index < kNumPegs, "peg index " << index << " out of range 0..11");
  return kBoardCentre + Vector3d(kPegXY[index][0], kPegXY[index][1], 0.022) * S;
}

Eigen::Isometry3d PegTransferEnv::block_link(int index) {
  DSP_DEMAND(index >= 0 && index <= 2, "block link index " << index << " out of range 0..2");
  static const double kLinks[3][3] = {{-0.005, 0, 0}, {0.0025, 0.00433, -120}, {0.0025, -0.00433, 120}};
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(kLinks[index][0], kLinks[index][1], 0) * S;
  t.linear() = Eigen::AngleAxisd(kLinks[index][2] * psm::kDeg, Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

double PegTransferEnv::board_top_z() { return kBoardCentre.z() + kBoardSize.z() / 2; }

Eigen::Isometry3d PegTransferEnv::waypoint_link_pose() const { return object_pose() * block_link(1); }

Eigen::Vector3d PegTransferEnv::start_position() const { return Vector3d(2.5, 0.25, 3.776); }

void PegTransferEnv::add_table_board_and_pegs(BulletWorld& world) {
  scene::add_table(world);
  btCollisionShape* board = world.own(std::make_unique<btBoxShape>(to_bt(Vector3d(kBoardSize / 2))));
  world.add_static(board, btTransform(btQuaternion::getIdentity(), to_bt(kBoardCentre)), 1.0);
  btCollisionShape* peg = world.own(std::make_unique<btCylinderShapeZ>(
      btVector3(btScalar(kPegRadius), btScalar(kPegRadius), btScalar(kPegLength / 2))));
  for (int i = 0; i < kNumPegs; ++i) {
    world.add_static(peg, btTransform(btQuaternion::getIdentity(), to_bt(peg_position(i))), 1.0);
  }
}

btRigidBody* PegTransferEnv::build_objects(Rng& rng) {
  add_table_board_and_pegs(*world_);
  // Shuffle pegs 0-5 and 6-11 separately (Fisher-Yates).
  for (int i = 0; i < kNumPegs; ++i) pegs_[i] = i;
  for (int half = 0; half < 2; ++half) {
    for (int i = 5; i > 0; --i) std::swap(pegs_[half * 6 + i], pegs_[half * 6 + int(rng.below(uint64_t(i + 1)))]);
  }
  btCollisionShape* block = scene::make_peg_block_shape(*world_);
  std::vector<btRigidBody*> blocks;
  std::vector<int> spawn_pegs;
  for (int b = 0; b < kNumBlocks; ++b) {
    const int p = pegs_[6 + b];
    const double yaw = rng.uniform(-30 * psm::kDeg, 30 * psm::kDeg);
    Isometry3d pose = Isometry3d::Identity();
    pose.translation() = peg_position(p) + Vector3d(0, 0, 0.03);
    pose.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
    btRigidBody* body = world_->add_dynamic(block, kBlockMass, to_bt(pose), 1.0);
    body->setRollingFriction(0);
    blocks.push_back(body);
    spawn_pegs.push_back(p);
  }
  // Shuffle the block list; the first is the (red) target.
  std::vector<int> order = {0, 1, 2, 3};
  for (int i = 3; i > 0; --i) std::swap(order[i], order[int(rng.below(uint64_t(i + 1)))]);
  distractors_.clear();
  for (int i = 1; i < kNumBlocks; ++i) distractors_.push_back(blocks[order[i]]);
  start_peg_ = spawn_pegs[order[0]];
  return blocks[order[0]];
}

void PegTransferEnv::sample_goal(Rng&) {
  // The settled blocks go to sleep at once instead of after Bullet's 2 s at rest: four resting
  // 6-hull compounds against the board and pegs dominate the step cost otherwise. A kinematic
  // jaw touching a sleeping block wakes it (Bullet's island manager), as do attach/release.
  for (btRigidBody* body : distractors_) body->setActivationState(ISLAND_SLEEPING);
  object_->setActivationState(ISLAND_SLEEPING);
  goal_ = peg_position(pegs_[0]);
  const Isometry3d wp = waypoint_link_pose();
  z0_ = wp.translation().z();
  yaw_target_ = aligned_yaw(psm::euler_xyz(wp.linear()).z());
}

bool PegTransferEnv::task_success() const {
  const Vector3d d = achieved_goal() - goal_;
  return d.head<2>().norm() < 0.005 * S && std::abs(d.z()) < 0.004 * S;
}

bool PegTransferEnv::task_lifted() const { return object_pose().translation().z() > goal_.z() + 0.01 * S; }

OracleParams PegTransferEnv::oracle_params() const {
  OracleParams p;
  p.gain = 0.7;
  p.tolerance = 2e-3;
  p.rotate = true;
  p.yaw_tolerance = 2 * psm::kDeg;
  p.default_jaw = 0.0;  // default action zeros: jaw open
  return p;
}

std::vector<GraspWaypoint> PegTransferEnv::clean_waypoints() const {
  const Vector3d p = waypoint_link_pose().translation();
  const Vector3d pp = peg_position(start_peg_);
  const double high = p.z() + 0.045 * S;
  const double grasp = p.z() + (0.003 + 0.0102) * S;
  const Vector3d place(goal_.x() + p.x() - pp.x(), goal_.y() + p.y() - pp.y(), high);
  return {
      {Vector3d(p.x(), p.y(), high), 0.5},  {Vector3d(p.x(), p.y(), grasp), 0.5}, {Vector3d(p.x(), p.y(), grasp), -0.5},
      {Vector3d(p.x(), p.y(), high), -0.5}, {place, -0.5},                       {place, 0.5},
  };
}

std::vector<GraspWaypoint> PegTransferEnv::perturbed_waypoints(int perturbation, Rng& rng) const {
  std::vector<GraspWaypoint> w = clean_waypoints();
  switch (perturbation) {
    case 1: {
      const GraspWaypoint detour{offset_in_workspace(w[3].position, rng, 0.08, 0.15), -0.5};
      w.insert(w.begin() + 4, detour);
      return w;
    }
    case 2:
      return with_double_grasp(w, 1, rng);
    case 3: {
      const Vector3d miss = offset_in_workspace(w[4].position, rng, 0.045, 0.07);
      w[4].position = miss;
      w[5].position = miss;
      return w;
    }
    default:
      DSP_FAIL("PegTransfer has no perturbation " << perturbation
                                                  << "; known: 0 (clean), 1 (bad_drag), 2 (double_grasp), 3 (miss_drop)");
  }
}

std::unique_ptr<Env> make_peg_transfer() { return std::make_unique<PegTransferEnv>(); }

}  // namespace dspbench
