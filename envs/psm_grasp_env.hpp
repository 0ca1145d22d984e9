// Shared machinery of the single-PSM grasping tasks (GauzeRetrieve, NeedlePick, PegTransfer):
// SurRoL's grasp mechanism (§3.6), the 19-D observation (§3.4) and the waypoint oracle (§3.7)
// with the paper's trajectory-level perturbations expressed as edited waypoint lists.
//
// Deliberate departures from SurRoL, forced by the kinematic arm (see psm_arm.hpp):
//  * Kinematic jaws have no force limit (SurRoL's jaw motors stop at 2 N). Closing jaws would
//    crush and eject the object, so a closing jaw stalls at the angle where both jaws first touch
//    the task object (the 2 N motor likewise stalls on it).
//  * Kinematic tool links do not collide with static geometry (board, pegs, tray).
//  * The grasp also activates at the substep where both closing jaws first touch the object
//    (besides SurRoL's test of the previous step's contacts at the start of a step): a kinematic
//    jaw would otherwise kick the light object away before the next step.
//  * With stalled kinematic jaws, the friction hold SurRoL relies on between activation and the
//    lift condition cannot be reproduced (Bullet's split-impulse contacts give no squeeze force),
//    so the fixed constraint is created right after the step in which the grasp activated; the
//    task's lift condition is still recorded (lifted()) but does not gate the attachment.
//  * The constraint joins the object to a collision-free kinematic proxy posed at link 5 (the EEF)
//    every substep; it has no force limit (SurRoL's is 20 N, never reached by these light objects).
//  * Activation from the previous step's contacts counts manifold points within kTouchSlack, since
//    a stalled jaw rests at contact distance ~0 and flickers across 0.
//  * While attached, the object does not collide with the arm's links: Bullet's split-impulse
//    penetration recovery ignores constraints and would shove the held object out of the jaws.
//    The grasp is therefore rigid until the jaw opens, and SurRoL's auto-release (neither jaw
//    touches the object) is dropped: with unlimited kinematic grip nothing can slip out.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "envs/bullet_world.hpp"
#include "envs/env.hpp"
#include "envs/psm_arm.hpp"
#include "envs/psm_grip.hpp"

namespace dspbench {

// One waypoint of the oracle: EEF target, yaw target (when the task rotates) and jaw command.
struct GraspWaypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double jaw = 0.0;
};

// Oracle constants of §3.7 for one task.
struct OracleParams {
  double gain = 0.4;            // k
  double tolerance = 1e-4;      // tau, real metres (compared with |e| / S)
  bool rotate = false;          // rotation term on action[3]
  double yaw_tolerance = 0.01;  // rad
  double default_jaw = -0.5;    // jaw action after the last waypoint
};

class PsmGraspEnv : public Env {
 public:
  static constexpr int kSubstepsPerStep = 48;
  static constexpr int kSettleSubsteps = 60;
  static constexpr int kObsDim = 19;
  static constexpr int kGoalDim = 3;
  static constexpr int kActDim = 5;
  static constexpr double kTouchSlack = 0.002;  // world units, activation contact slack

  ~PsmGraspEnv() override;

  StepResult reset(uint64_t seed) override;
  StepResult step(const VecD& action) override;
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  std::vector<double> state_vector() const override;

  // Privileged views for experts and tests.
  const PsmArm& arm() const;
  const btRigidBody* object_body() const { return object_; }
  Eigen::Isometry3d object_pose() const;  // centre-of-mass frame
  // Waypoint link of obs[13:19] (needle apex, gauze base, block link 1).
  virtual Eigen::Isometry3d waypoint_link_pose() const = 0;
  virtual Eigen::Vector3d achieved_goal() const = 0;
  Eigen::Vector3d goal() const { return goal_; }
  bool grasp_activated() const { return activated_; }
  bool grasp_attached() const { return grip_.attached(); }
  // The task's SurRoL lift condition at this moment (§3.6 step 2).
  bool lifted() const;
  bool success() const;
  // Test hook: teleports the object (COM frame) at rest and drops any grasp.
  void set_object_pose(const Eigen::Isometry3d& com_pose);
  // Simulates `substeps` with the arm held where it is (tests).
  void settle(int substeps);

 protected:
  PsmGraspEnv() = default;

  // Builds the task's fixed scene and object in world_ and returns the object body. The arm
  // exists already.
  virtual btRigidBody* build_objects(Rng& rng) = 0;
  // EEF start pose of §4.
  virtual Eigen::Vector3d start_position() const = 0;
  // Called after settling: samples goal_ and records z0.
  virtual void sample_goal(Rng& rng) = 0;
  virtual bool task_success() const = 0;
  // z of the lifted quantity (object or waypoint link) and the lift threshold above z0.
  virtual bool task_lifted() const = 0;
  virtual bool rotation_enabled() const = 0;
  virtual OracleParams oracle_params() const = 0;
  // Clean waypoints and the yaw target, built from the settled scene.
  virtual std::vector<GraspWaypoint> clean_waypoints() const = 0;
  virtual double yaw_target() const { return 0.0; }
  // Perturbed waypoint list for `perturbation` >= 1 (throws for unknown numbers).
  virtual std::vector<GraspWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const = 0;
  virtual const char* task_name() const = 0;

  // Yaw (psi or psi + pi) closest to the EEF yaw at goal time.
  double aligned_yaw(double object_yaw) const;

  std::unique_ptr<BulletWorld> world_;
  std::unique_ptr<PsmArm> arm_;
  btRigidBody* object_ = nullptr;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  double z0_ = 0.0;
  double start_yaw_ = 0.0;

 private:
  void destroy();
  void simulate(int substeps);
  void jaw_stall();
  void release();
  bool state_is_finite() const;
  StepResult observe(bool finite) const;

  PsmGrip grip_;
  bool activated_ = false;
  bool closing_ = false;  // the jaw command of the current step is "close"
  double stall_angle_ = 0.0;  // jaw angle at which the closing jaws last stalled on the object
};

// Uniform horizontal offset of random direction with length in [lo, hi] (world units).
Eigen::Vector3d random_planar_offset(Rng& rng, double lo, double hi);
// `target` moved by such an offset, mirrored back when it would leave the EEF workspace's xy box,
// so the arm's clipping cannot bring it back toward the original target.
Eigen::Vector3d offset_in_workspace(const Eigen::Vector3d& target, Rng& rng, double lo, double hi);
// The same inside an explicit workspace box (the two-arm tasks have their own per arm).
Eigen::Vector3d offset_in_workspace(const Eigen::Vector3d& target, const Workspace& workspace, Rng& rng, double lo,
                                    double hi);

// Perturbation edits of a clean list whose waypoint `grasp` descends open to the grasp point and
// whose waypoint grasp + 1 closes there.
// double_grasp: a first attempt closes 0.02-0.03 (world) above the grasp point on nothing,
// reopens, and the clean descent and grasp follow.
std::vector<GraspWaypoint> with_double_grasp(const std::vector<GraspWaypoint>& clean, size_t grasp, Rng& rng);
// didnt_grasp: the descent stops 0.02-0.03 above the grasp point, the jaws close on nothing there,
// and the rest of the movement follows unchanged.
std::vector<GraspWaypoint> with_missed_grasp(const std::vector<GraspWaypoint>& clean, size_t grasp, Rng& rng);
// The clean approach of the pick-and-carry tasks (NeedlePick, GauzeRetrieve) to the point `at`
// of an object whose waypoint link rested at height `z0`: open 0.5 cm (scaled) above the grasp
// height (the link's z plus the jaw's (-0.0007 + 0.0102) x scaling), descend open, close.
std::vector<GraspWaypoint> grasp_from_above(const Eigen::Vector3d& at, double z0);
// Where the EEF carries a grasped object to reach `goal`: 1.02 cm (scaled) above it (EEF = tip + 1.02 cm).
Eigen::Vector3d carry_point(const Eigen::Vector3d& goal);
// The perturbations of the pick-and-carry tasks (NeedlePick, GauzeRetrieve): 1 double_grasp,
// 2 didnt_grasp, 3 wrong_goal (waypoint `carry` goes 0.06-0.10 away from `goal`, still 0.0102·S above).
std::vector<GraspWaypoint> pick_and_carry_variant(const std::string& task, std::vector<GraspWaypoint> clean,
                                                  int perturbation, size_t grasp, size_t carry,
                                                  const Eigen::Vector3d& goal, Rng& rng);

}  // namespace dspbench
