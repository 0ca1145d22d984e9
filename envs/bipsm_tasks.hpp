// The two-PSM tasks of SurRoL (§9 NeedleRegrasp, §10 BiPegTransfer).
//
// Departures from SurRoL beyond those of BiPsmEnv (bipsm_env.hpp):
//  * NeedleRegrasp's setup loop parks the needle out of the dynamics (DISABLE_SIMULATION) while PSM1
//    moves, since this world has no ground plane to catch it at SurRoL's parking spot; and the grasp
//    activates by the jaw stall during the pinned close instead of by the explicit activation SurRoL
//    runs after unpinning (same outcome: PSM1 holds, or the attempt is resampled). The loop gives up
//    with an error after kMaxSetupAttempts.
//  * BiPegTransfer's settled blocks are put to sleep at once, as in PegTransfer (step cost).
//  * The trajectory-level perturbations are this suite's concrete readings of the paper's one-line
//    definitions (appendix); the TaskSpec descriptions state them.
#pragma once

#include <array>
#include <vector>

#include "envs/bipsm_env.hpp"
#include "envs/psm_scene.hpp"

namespace dspbench {

// NeedleRegrasp-v0: PSM1 starts holding a needle (vertical plane) at link 5; PSM2 takes it over at
// link 4 and carries link 4 to a goal near its workspace centre. Pitch mode.
class NeedleRegraspEnv : public BiPsmEnv {
 public:
  static constexpr int kMaxSetupAttempts = 200;

  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  // Waypoint 1 = needle link 4 (PSM2's grasp point), waypoint 2 = link 5 (PSM1's).
  Eigen::Isometry3d waypoint_link_pose(int index) const override;
  Eigen::Vector3d achieved_goal() const override { return waypoint_link_pose(0).translation(); }
  static Workspace workspace_of(int index);
  // Grasp-until-held attempts the last reset needed (SurRoL's setup loop).
  int setup_attempts() const { return setup_attempts_; }

 protected:
  Workspace workspace(int index) const override { return workspace_of(index); }
  PsmArm::RotationMode rotation_mode() const override { return PsmArm::RotationMode::kPitch; }
  Eigen::Isometry3d start_pose(int index) const override;
  btRigidBody* build_objects(Rng& rng) override;
  void prepare(Rng& rng) override;
  void sample_goal(Rng& rng) override;
  bool task_success() const override;
  BiOracleParams oracle_params() const override;
  std::vector<BiWaypoint> clean_waypoints() const override;
  std::vector<BiWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const override;
  const char* task_name() const override { return "NeedleRegrasp"; }

 private:
  scene::Needle needle_;
  int setup_attempts_ = 0;
};

// BiPegTransfer-v0: PSM2 lifts the red block off its -y peg, hands it to PSM1 above the y = 0 line,
// and PSM1 drops it over a goal peg on the +y side. Yaw mode.
class BiPegTransferEnv : public BiPsmEnv {
 public:
  static constexpr int kNumPegs = 12;
  static constexpr int kNumBlocks = 6;

  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  // Waypoint 1 = block link 1 (PSM1's grasp side), waypoint 2 = block link 2 (PSM2's).
  Eigen::Isometry3d waypoint_link_pose(int index) const override;
  Eigen::Vector3d achieved_goal() const override { return object_pose().translation(); }
  static Workspace workspace_of(int index);
  int goal_peg() const { return pegs_[0]; }
  int start_peg() const { return start_peg_; }

 protected:
  Workspace workspace(int index) const override { return workspace_of(index); }
  PsmArm::RotationMode rotation_mode() const override { return PsmArm::RotationMode::kYaw; }
  Eigen::Isometry3d start_pose(int index) const override;
  btRigidBody* build_objects(Rng& rng) override;
  void sample_goal(Rng& rng) override;
  bool task_success() const override;
  BiOracleParams oracle_params() const override;
  std::vector<BiWaypoint> clean_waypoints() const override;
  std::vector<BiWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const override;
  const char* task_name() const override { return "BiPegTransfer"; }

 private:
  std::array<int, kNumPegs> pegs_{};  // shuffled peg order: [0] goal, [6..11] block spawns
  int start_peg_ = 0;
  std::array<double, 2> yaw_target_{0.0, 0.0};
  std::vector<btRigidBody*> distractors_;
};

}  // namespace dspbench
