// One PSM inside a BulletWorld, driven the way SurRoL drives it.
//
// The arm is simulated in joint space: PyBullet's position motors (Kp 0.1, Kd 1, a huge force
// limit) make every joint remove 10 % of its remaining error per 1/240 s substep, whatever the
// link inertia, so integrating that law directly reproduces the arm without a multibody. The
// links that carry collision shapes in the URDF (tool roll, tool pitch, both jaws) exist in the
// world as kinematic bodies posed from forward kinematics after each integration step.
#pragma once

#include <array>

#include <Eigen/Geometry>

#include "envs/bullet_world.hpp"
#include "envs/psm_kinematics.hpp"

namespace dspbench {

// Axis-aligned EEF workspace box in world units (SurRoL's WORKSPACE_LIMITS with the tip
// offset already added, times S).
struct Workspace {
  Eigen::Vector3d low;
  Eigen::Vector3d high;
};

class PsmArm {
 public:
  // How action[3] is read (§3.3): yaw mode everywhere except NeedleRegrasp's pitch mode.
  enum class RotationMode { kYaw, kPitch };
  // Collision links, in URDF order.
  enum Link { kToolRoll = 0, kToolPitch = 1, kJaw1 = 2, kJaw2 = 3 };
  static constexpr int kNumCollisionLinks = 4;
  // Opening used by action[4] >= 0, and the per-substep motor gain of PyBullet's defaults.
  static constexpr double kJawOpenAngle = 40.0 * psm::kDeg;
  static constexpr double kMotorGain = 0.1;

  PsmArm(BulletWorld& world, psm::ArmSide side, const Workspace& workspace, RotationMode mode);

  // Places the EEF at `pose_world` by IK from q = 0, teleports the joints there and makes it the
  // motor target (SurRoL's reset_joint). Throws Error if the pose is unreachable.
  void reset_to_pose(const Eigen::Isometry3d& pose_world);
  void reset_joints(const psm::Joints& q);

  // SurRoL's per-arm _set_action for a 5-vector [dx, dy, dz, rotation, jaw] already in [-1, 1].
  // Returns false when IK failed or broke a limit and the previous targets were kept.
  bool apply_action(const double* action);
  // Commands the EEF to a world pose; keeps the old targets (returns false) if IK fails.
  bool command_pose(const Eigen::Isometry3d& pose_world);
  // Jaw opening angle in radians (0 = closed).
  void command_jaw(double angle);

  // Advances the joint motors by one substep and poses the collision bodies; call right
  // before BulletWorld::step.
  void substep();

  const psm::Joints& joints() const { return q_; }
  const psm::Joints& joint_targets() const { return q_target_; }
  double jaw_angle() const { return jaw_[1] - jaw_[0]; }
  const Eigen::Isometry3d& eef_pose() const { return links_.eef; }
  Eigen::Vector3d eef_position() const { return links_.eef.translation(); }
  Eigen::Vector3d tip_position() const { return links_.tip.translation(); }
  // Robot observation (§3.4): EEF position, EEF Euler XYZ, jaw angle.
  void write_observation(double* out7) const;
  // Joint values, targets and jaws, for digests.
  void append_state(std::vector<double>& out) const;

  btRigidBody* collision_body(Link link) const { return bodies_[link]; }
  // Whether the last simulated substep left a contact between `link` and `object` (the grasp
  // test of §3.6 asks this for both jaws).
  bool link_touches(Link link, const btCollisionObject* object) const;

 private:
  void update_links();
  void place_bodies(bool teleport);

  BulletWorld& world_;
  psm::ArmSide side_;
  Workspace workspace_;
  RotationMode mode_;
  Eigen::Isometry3d base_world_;
  Eigen::Isometry3d rcm_world_;
  psm::Joints q_{};
  psm::Joints q_target_{};
  std::array<double, 2> jaw_{0.0, 0.0};         // gripper1, gripper2 joint values
  std::array<double, 2> jaw_target_{0.0, 0.0};
  psm::LinkPoses links_;
  std::array<btRigidBody*, kNumCollisionLinks> bodies_{};
  // Shape placement inside each link frame (the URDF meshes are not centred on their link).
  std::array<Eigen::Isometry3d, kNumCollisionLinks> shape_offsets_;
};

}  // namespace dspbench
