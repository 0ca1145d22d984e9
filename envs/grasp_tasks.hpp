// The single-PSM grasping tasks of SurRoL (§6 GauzeRetrieve, §7 NeedlePick, §8 PegTransfer).
#pragma once

#include <array>

#include "envs/psm_grasp_env.hpp"
#include "envs/psm_scene.hpp"

namespace dspbench {

// NeedlePick-v0: grasp the needle on the tray pad at its apex and carry the apex to a goal.
class NeedlePickEnv : public PsmGraspEnv {
 public:
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  Eigen::Isometry3d waypoint_link_pose() const override { return needle_.waypoint_pose(1); }
  Eigen::Vector3d achieved_goal() const override { return waypoint_link_pose().translation(); }

 protected:
  btRigidBody* build_objects(Rng& rng) override;
  Eigen::Vector3d start_position() const override;
  void sample_goal(Rng& rng) override;
  bool task_success() const override;
  bool task_lifted() const override;
  bool rotation_enabled() const override { return true; }
  OracleParams oracle_params() const override;
  std::vector<GraspWaypoint> clean_waypoints() const override;
  double yaw_target() const override { return yaw_target_; }
  std::vector<GraspWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const override;
  const char* task_name() const override { return "NeedlePick"; }

 private:
  scene::Needle needle_;
  double yaw_target_ = 0.0;
};

// GauzeRetrieve-v0: pick a gauze box off the tray floor and carry it to a goal in the air.
class GauzeRetrieveEnv : public PsmGraspEnv {
 public:
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  // The gauze's waypoint link is its base.
  Eigen::Isometry3d waypoint_link_pose() const override { return object_pose(); }
  Eigen::Vector3d achieved_goal() const override { return object_pose().translation(); }
  // World z of the tray floor the gauze rests on.
  static double floor_top_z();

 protected:
  btRigidBody* build_objects(Rng& rng) override;
  Eigen::Vector3d start_position() const override;
  void sample_goal(Rng& rng) override;
  bool task_success() const override;
  bool task_lifted() const override;
  bool rotation_enabled() const override { return false; }
  OracleParams oracle_params() const override;
  std::vector<GraspWaypoint> clean_waypoints() const override;
  std::vector<GraspWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const override;
  const char* task_name() const override { return "GauzeRetrieve"; }
};

// PegTransfer-v0: lift the red block off its peg on the -y side and drop it over a goal peg on
// the +y side.
class PegTransferEnv : public PsmGraspEnv {
 public:
  static constexpr int kNumPegs = 12;
  static constexpr int kNumBlocks = 4;

  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  // Block waypoint link 1 (a side midpoint, x axis toward the block centre).
  Eigen::Isometry3d waypoint_link_pose() const override;
  Eigen::Vector3d achieved_goal() const override { return object_pose().translation(); }
  // World frame of peg `index` (its cylinder's centre, z = 3.5405).
  static Eigen::Vector3d peg_position(int index);
  // Block waypoint link `index` (0..2) in the block frame.
  static Eigen::Isometry3d block_link(int index);
  static double board_top_z();
  // The fixed scene of both peg tasks: table, peg board and its 12 pegs.
  static void add_table_board_and_pegs(BulletWorld& world);
  int goal_peg() const { return pegs_[0]; }
  int start_peg() const { return start_peg_; }

 protected:
  btRigidBody* build_objects(Rng& rng) override;
  Eigen::Vector3d start_position() const override;
  void sample_goal(Rng& rng) override;
  bool task_success() const override;
  bool task_lifted() const override;
  bool rotation_enabled() const override { return true; }
  OracleParams oracle_params() const override;
  std::vector<GraspWaypoint> clean_waypoints() const override;
  double yaw_target() const override { return yaw_target_; }
  std::vector<GraspWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const override;
  const char* task_name() const override { return "PegTransfer"; }

 private:
  std::array<int, kNumPegs> pegs_{};  // shuffled peg order: [0] goal, [6..9] block spawns
  int start_peg_ = 0;                 // peg the target block was spawned on
  double yaw_target_ = 0.0;
  std::vector<btRigidBody*> distractors_;
};

}  // namespace dspbench
