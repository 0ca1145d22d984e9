#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/bipsm_tasks.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/psm_grasp_env.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double S = psm::kScaling;

constexpr double kBlockMass = 0.01;
constexpr double kOpen = 0.5;
constexpr double kClose = -0.5;

}  // namespace

const TaskSpec& BiPegTransferEnv::task_spec() {
  static const TaskSpec spec = [] {
    TaskSpec s;
    s.name = "BiPegTransfer";
    s.arm = "Bi-PSM";
    s.description =
        "PSM2 lifts a block off its peg, hands it over to PSM1 above the y = 0 line, and PSM1 drops it over a goal "
        "peg; success when the block is within 0.025 (world) of the peg in xy and 0.02 in z, i.e. sits on the peg.";
    s.obs_dim = kObsDim;
    s.goal_dim = kGoalDim;
    s.act_dim = kActDim;
    s.horizon = 50;
    s.perturbations = {
        {1, "bad_transfer",
         "Poorly coordinated hand-over: PSM2 presents the block 0.06-0.10 (world) along x and up to 0.03 higher "
         "than the clean hand-over point and PSM1 takes it there, then places it as the clean expert."},
        {2, "double_grasp",
         "Requires two attempts: PSM2 first closes 0.02-0.03 (world) above the block wall on nothing, reopens, then "
         "descends and grasps as the clean expert."},
        {3, "miss_drop",
         "Fails to deploy the block at the target: PSM1 releases it 0.045-0.07 (world) beside the goal peg."},
    };
    return s;
  }();
  return spec;
}

Workspace BiPegTransferEnv::workspace_of(int index) {
  const double y_low = index == 0 ? 0.0 : -0.05;
  const double y_high = index == 0 ? 0.05 : 0.0;
  return {Vector3d(0.50, y_low, 0.686 + 0.0102) * S, Vector3d(0.60, y_high, 0.745 + 0.0102) * S};
}

Eigen::Isometry3d BiPegTransferEnv::start_pose(int index) const {
  const Workspace ws = workspace_of(index);
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(ws.low.x(), index == 0 ? ws.high.y() : ws.low.y(), ws.high.z());
  t.linear() = psm::rotation_from_euler_xyz(-90 * psm::kDeg, 0, 90 * psm::kDeg);
  return t;
}

Eigen::Isometry3d BiPegTransferEnv::waypoint_link_pose(int index) const {
  DSP_DEMAND(index == 0 || index == 1, "BiPegTransfer: waypoint index " << index << " is not 0 or 1");
  return object_pose() * PegTransferEnv::block_link(index + 1);
}

btRigidBody* BiPegTransferEnv::build_objects(Rng& rng) {
  PegTransferEnv::add_table_board_and_pegs(*world_);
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
    pose.translation() = PegTransferEnv::peg_position(p) + Vector3d(0, 0, 0.03);
    pose.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
    btRigidBody* body = world_->add_dynamic(block, kBlockMass, to_bt(pose), 1.0);
    body->setRollingFriction(0);
    blocks.push_back(body);
    spawn_pegs.push_back(p);
  }
  // Shuffle the block list; the first is the (red) target.
  std::array<int, kNumBlocks> order{};
  for (int i = 0; i < kNumBlocks; ++i) order[i] = i;
  for (int i = kNumBlocks - 1; i > 0; --i) std::swap(order[i], order[int(rng.below(uint64_t(i + 1)))]);
  distractors_.clear();
  for (int i = 1; i < kNumBlocks; ++i) distractors_.push_back(blocks[order[i]]);
  start_peg_ = spawn_pegs[order[0]];
  return blocks[order[0]];
}

void BiPegTransferEnv::sample_goal(Rng&) {
  // Settled blocks sleep at once (as in PegTransfer): six resting compounds would dominate the step
  // cost. A touching kinematic jaw, attach and release wake them.
  for (btRigidBody* body : distractors_) body->setActivationState(ISLAND_SLEEPING);
  object_->setActivationState(ISLAND_SLEEPING);
  goal_ = PegTransferEnv::peg_position(pegs_[0]);
  for (int i = 0; i < 2; ++i) yaw_target_[i] = aligned_yaw(psm::euler_xyz(waypoint_link_pose(i).linear()).z(), i);
}

bool BiPegTransferEnv::task_success() const {
  const Vector3d d = achieved_goal() - goal_;
  return d.head<2>().norm() < 0.005 * S && std::abs(d.z()) < 0.004 * S;
}

BiOracleParams BiPegTransferEnv::oracle_params() const {
  BiOracleParams p;
  p.gain = 0.7;
  p.tolerance = 2e-3;
  p.rotation_unit = 1.0;  // raw radians
  p.rotation_tolerance = 2 * psm::kDeg;
  p.default_jaw = {0.0, 0.0};  // default action zeros: jaws open
  return p;
}

std::vector<BiWaypoint> BiPegTransferEnv::clean_waypoints() const {
  const Vector3d p1 = waypoint_link_pose(0).translation();
  const Vector3d p2 = waypoint_link_pose(1).translation();
  const Vector3d pp = PegTransferEnv::peg_position(start_peg_);
  const double h = 0.01 * S;
  // Hand-over above the y = 0 line, keeping each grasp's offset from the peg.
  const Vector3d m1(p1.x(), p1.y() - pp.y(), p1.z() + 0.043 * S);
  const Vector3d m2(p2.x(), p2.y() - pp.y(), p2.z() + 0.043 * S);
  const Vector3d above2(p2.x(), p2.y(), m2.z());
  const Vector3d grasp2(p2.x(), p2.y(), p2.z() + (0.003 + 0.0102) * S);
  const Vector3d place(goal_.x() + p1.x() - pp.x(), goal_.y() + p1.y() - pp.y(), m1.z());
  const Vector3d up(0, 0, h);
  auto wp = [&](const Vector3d& t1, double j1, const Vector3d& t2, double j2) {
    BiWaypoint w;
    w.position = {t1, t2};
    w.rotation = yaw_target_;
    w.jaw = {j1, j2};
    return w;
  };
  return {
      wp(m1 + up, kOpen, above2, kOpen),    // 0 above the object
      wp(m1 + up, kOpen, grasp2, kOpen),    // 1 PSM2 approach
      wp(m1 + up, kOpen, grasp2, kClose),   // 2 PSM2 grasp
      wp(m1 + up, kOpen, above2, kClose),   // 3 lift
      wp(m1 + up, kOpen, m2, kClose),       // 4 to the middle
      wp(m1, kOpen, m2, kClose),            // 5 PSM1 pre-grasp
      wp(m1, kClose, m2, kClose),           // 6 PSM1 grasp (stalls; PSM2 still holds)
      wp(m1, kClose, m2, kOpen),            // 7 PSM2 release: hand-over
      wp(m1, kClose, m2 + up, kOpen),       // 8 PSM2 up
      wp(place, kClose, m2 + up, kOpen),    // 9 above the goal
      wp(place, kOpen, m2 + up, kOpen),     // 10 drop
  };
}

std::vector<BiWaypoint> BiPegTransferEnv::perturbed_waypoints(int perturbation, Rng& rng) const {
  std::vector<BiWaypoint> w = clean_waypoints();
  switch (perturbation) {
    case 1: {
      // The hand-over moves; both arms keep their grasp offsets, so PSM1's place still fits.
      double dx = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(0.06, 0.10);
      const double dz = rng.uniform(0.0, 0.03);
      const double x = w[4].position[1].x();
      const Workspace ws = workspace_of(1);
      if (x + dx < ws.low.x() || x + dx > ws.high.x()) dx = -dx;
      for (size_t k = 4; k < w.size(); ++k) {
        if (k <= 8) w[k].position[0] += Vector3d(dx, 0, dz);
        w[k].position[1] += Vector3d(dx, 0, dz);
      }
      return w;
    }
    case 2: {
      // PSM2's first attempt closes 0.02-0.03 above the wall on nothing and reopens (with_double_grasp).
      const double rise = rng.uniform(0.02, 0.03);
      BiWaypoint miss = w[1];
      miss.position[1].z() += rise;
      BiWaypoint close = miss;
      close.jaw[1] = kClose;
      w.insert(w.begin() + 1, {miss, close, miss});
      return w;
    }
    case 3: {
      const Vector3d miss = offset_in_workspace(w[9].position[0], workspace_of(0), rng, 0.045, 0.07);
      w[9].position[0] = miss;
      w[10].position[0] = miss;
      return w;
    }
    default:
      DSP_FAIL("BiPegTransfer has no perturbation "
                   << perturbation << "; known: 0 (clean), 1 (bad_transfer), 2 (double_grasp), 3 (miss_drop)");
  }
}

std::unique_ptr<Env> make_bi_peg_transfer() { return std::make_unique<BiPegTransferEnv>(); }

}  // namespace dspbench
