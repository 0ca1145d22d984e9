// PSM (da Vinci Patient Side Manipulator) kinematics as SurRoL models it.
//
// Two descriptions of the same arm live here: the modified-DH chain (RCM frame, real metres),
// which the closed-form IK inverts, and the URDF joint chain (world units, scaled by S), which
// poses the collision links. They agree on link 5 (the end effector); a unit test checks it.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Geometry>

namespace dspbench::psm {

// Every PSM task loads its URDFs with globalScaling 5: world units are 5x real metres.
inline constexpr double kScaling = 5.0;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

// q1..q6: outer yaw, outer pitch, insertion (real metres), tool roll, wrist pitch, wrist yaw.
using Joints = std::array<double, 6>;

// SurRoL's own joint limits (tighter than the URDF's), checked before every command.
inline constexpr Joints kLowerLimits = {-91 * kDeg, -53 * kDeg, 0.0, -260 * kDeg, -80 * kDeg, -80 * kDeg};
inline constexpr Joints kUpperLimits = {91 * kDeg, 53 * kDeg, 0.24, 260 * kDeg, 80 * kDeg, 80 * kDeg};

bool within_limits(const Joints& q);

// Which arm of the scene: PSM1 (right of the table, +y) or PSM2 (bimanual tasks, -y).
enum class ArmSide { kPsm1, kPsm2 };

// URDF base frame of the arm in world units.
Eigen::Isometry3d base_world_pose(ArmSide side);
// Remote-centre-of-motion frame (the DH base) in world units.
Eigen::Isometry3d rcm_world_pose(ArmSide side);

// DH frame `frame` (1..6) relative to the RCM frame, real metres. Frame 6 = end effector.
Eigen::Isometry3d dh_forward(const Joints& q, int frame = 6);

// Closed-form IK for a frame-6 target in the RCM frame (real metres). Returns the solution
// inside the limits nearest to `current`, or nothing if no wrist candidate is admissible.
std::optional<Joints> dh_inverse(const Eigen::Isometry3d& target_rcm, const Joints& current);

// World-unit poses of the URDF links used by the simulation: 3 tool_roll, 4 tool_pitch,
// 5 tool_yaw (EEF), 6 and 7 jaws, 8 tool tip. `jaw1`/`jaw2` are the gripper joint angles.
struct LinkPoses {
  Eigen::Isometry3d roll, pitch, eef, jaw1, jaw2, tip;
};
LinkPoses urdf_link_poses(const Eigen::Isometry3d& base_world, const Joints& q, double jaw1, double jaw2);

// World EEF pose -> RCM-frame target in real metres, and back.
Eigen::Isometry3d world_to_rcm(const Eigen::Isometry3d& rcm_world, const Eigen::Isometry3d& pose_world);
Eigen::Isometry3d rcm_to_world(const Eigen::Isometry3d& rcm_world, const Eigen::Isometry3d& pose_rcm);

// Extrinsic XYZ Euler angles as PyBullet reports them: R = Rz(yaw)·Ry(pitch)·Rx(roll).
Eigen::Vector3d euler_xyz(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d rotation_from_euler_xyz(double roll, double pitch, double yaw);

// Angle wrapped to (-pi, pi].
double wrap_angle(double angle);
// Of the two yaws that grasp a symmetric object of yaw `object_yaw` (psi and psi + pi, wrapped),
// the one closer to `start_yaw`: the wrist then turns the shorter way.
double aligned_yaw(double object_yaw, double start_yaw);

}  // namespace dspbench::psm
