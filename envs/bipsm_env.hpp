// Shared machinery of the two-PSM (Bi-PSM) tasks NeedleRegrasp and BiPegTransfer: SurRoL's
// PsmsEnv with PSM1 (+y) and PSM2 (-y) (§2.1), the 10-D action [PSM1 0..4, PSM2 5..9] (§3.3), the
// 35-D observation (§3.4), the one-holder grasp mechanism with hand-over (§3.6) and a two-arm
// waypoint oracle (§3.7, a waypoint is finished only when both arms have reached it).
//
// Deliberate departures from SurRoL: those of the single-arm PsmGraspEnv (psm_grasp_env.hpp),
// applied to each arm because both are the same kinematic PsmArm, plus one for the hand-over:
//  * a closing jaw stalls where both jaws first touch a free task object (the 2 N motor stalls on it);
//  * the grasp also activates at the substep where both closing jaws of an arm first touch the
//    object, if no arm holds it;
//  * the fixed constraint (to a collision-free proxy at that arm's link 5, no force limit) is created
//    right after activation; the tasks' lift conditions (BiPegTransfer block z > goal z + 0.05,
//    NeedleRegrasp always true) do not gate it;
//  * the held object does not collide with the holder's links (it does with the other arm's), and
//    the auto-release when neither jaw touches the object is dropped;
//  * kinematic tool links do not collide with static geometry;
//  * hand-over: the receiver's closing jaws stall at their first contact with the object the other
//    arm holds (a kinematic jaw cannot push a rigidly held object aside, and closing on would bury
//    it in the object); when the giver releases, a receiver resting on the object with at least one
//    jaw takes it over at once. In SurRoL the held object yields a little to the receiver's jaws
//    (its constraint is limited to 20 N), so both of them touch it when the giver lets go.
// Only one arm can hold at a time (SurRoL's `activated` in {-1, 0, 1}). Within a step the arms are
// processed in SurRoL's order, PSM1 then PSM2: an arm whose jaw action is < 0 activates if nobody
// holds and both its jaws touch the object (from the previous step's contacts, within kTouchSlack);
// an arm whose jaw action is >= 0 releases if it is the holder. So when the giver opens, the
// receiver, already closed on the object, re-activates through its contacts without reopening.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "envs/bullet_world.hpp"
#include "envs/env.hpp"
#include "envs/psm_arm.hpp"
#include "envs/psm_grip.hpp"

namespace dspbench {

// One waypoint of the two-arm oracle: per arm the EEF target, the rotation target (yaw or pitch,
// radians) and the jaw command.
struct BiWaypoint {
  std::array<Eigen::Vector3d, 2> position{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, 2> rotation{0.0, 0.0};
  std::array<double, 2> jaw{0.0, 0.0};
};

// Oracle constants of §9/§10.
struct BiOracleParams {
  double gain = 0.5;           // k
  double tolerance = 1e-4;     // tau, real metres, per arm
  double rotation_unit = 1.0;  // rotation term = clip((target - current) / unit, +-1)
  double rotation_tolerance = 2.0;  // finished when |rotation term| < this, per arm
  std::array<double, 2> default_jaw{0.0, 0.0};  // jaw actions after the last waypoint
};

class BiPsmEnv : public Env {
 public:
  static constexpr int kSubstepsPerStep = 48;
  static constexpr int kSettleSubsteps = 60;
  static constexpr int kObsDim = 35;
  static constexpr int kGoalDim = 3;
  static constexpr int kActDim = 10;
  static constexpr int kNoHolder = PsmGrip::kNobody;
  static constexpr double kTouchSlack = 0.002;  // world units, activation contact slack

  ~BiPsmEnv() override;

  StepResult reset(uint64_t seed) override;
  StepResult step(const VecD& action) override;
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  std::vector<double> state_vector() const override;

  // Privileged views for experts and tests. `index` 0 is PSM1, 1 is PSM2.
  const PsmArm& arm(int index) const;
  const btRigidBody* object_body() const { return object_; }
  Eigen::Isometry3d object_pose() const;  // centre-of-mass frame
  // Waypoint links of obs[23:29] (index 0) and obs[29:35] (index 1).
  virtual Eigen::Isometry3d waypoint_link_pose(int index) const = 0;
  virtual Eigen::Vector3d achieved_goal() const = 0;
  Eigen::Vector3d goal() const { return goal_; }
  // The arm holding the object (0, 1) or kNoHolder.
  int holder() const { return grip_.holder(); }
  bool grasp_attached() const { return grip_.attached(); }
  // Whether a jaw of arm `index` touches the object (within kTouchSlack) after the last substep;
  // always true for the holder, whose links no longer collide with it.
  bool jaw_touches_object(int index) const;
  bool success() const { return task_success(); }
  // Test hook: teleports the object (COM frame) at rest and drops any grasp.
  void set_object_pose(const Eigen::Isometry3d& com_pose);
  // Simulates `substeps` with the arms held where they are (tests).
  void settle(int substeps);

 protected:
  BiPsmEnv() = default;

  virtual Workspace workspace(int index) const = 0;
  virtual PsmArm::RotationMode rotation_mode() const = 0;
  virtual Eigen::Isometry3d start_pose(int index) const = 0;
  // Builds the task's fixed scene and object in world_ and returns the object body; the arms exist.
  virtual btRigidBody* build_objects(Rng& rng) = 0;
  // Runs after build_objects, before the 60 settling substeps (NeedleRegrasp's setup loop).
  virtual void prepare(Rng&) {}
  // Called after settling: samples goal_.
  virtual void sample_goal(Rng& rng) = 0;
  virtual bool task_success() const = 0;
  virtual BiOracleParams oracle_params() const = 0;
  virtual std::vector<BiWaypoint> clean_waypoints() const = 0;
  // Perturbed waypoint list for `perturbation` >= 1 (throws for unknown numbers).
  virtual std::vector<BiWaypoint> perturbed_waypoints(int perturbation, Rng& rng) const = 0;
  virtual const char* task_name() const = 0;

  // Yaw (psi or psi + pi) closest to arm `index`'s EEF yaw at reset.
  double aligned_yaw(double object_yaw, int index) const;
  // Runs `substeps` physics substeps with the grasp mechanism (jaw stall, activation) active.
  void simulate(int substeps);
  // Commands arm `index`'s jaw: an opening angle (rad, not a close) or a close (stalls on the object).
  void open_jaw(int index, double angle);
  void close_jaw(int index);

  std::unique_ptr<BulletWorld> world_;
  std::array<std::unique_ptr<PsmArm>, 2> arms_;
  btRigidBody* object_ = nullptr;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();

 private:
  void destroy();
  void jaw_stall();
  void stall(int index);
  void attach(int index);
  void release();
  bool state_is_finite() const;
  StepResult observe(bool finite) const;

  PsmGrip grip_;
  std::array<bool, 2> closing_{false, false};  // the arm's jaw command of the current step is "close"
  std::array<bool, 2> stalled_{false, false};  // the closing jaws stalled on the object
  std::array<double, 2> stall_angle_{0.0, 0.0};
  std::array<double, 2> start_yaw_{0.0, 0.0};
};

// Tip-to-EEF conversion of SurRoL's pose_tip2eef: the EEF (link 5) position for a tip (link 8)
// at `tip_position` with orientation `tip_rotation` (world).
Eigen::Vector3d eef_from_tip(const Eigen::Vector3d& tip_position, const Eigen::Matrix3d& tip_rotation);
// The EEF pose that puts the tip at `tip_pose`.
Eigen::Isometry3d eef_pose_from_tip(const Eigen::Isometry3d& tip_pose);

}  // namespace dspbench
