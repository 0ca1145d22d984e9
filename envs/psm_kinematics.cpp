#include "envs/psm_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "envs/dh.hpp"

namespace dspbench::psm {
namespace {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

using dh::rot_x;
using dh::rot_z;

// Distance from the RCM to the pitch/roll wrist when the insertion joint reads 0 (DH table).
constexpr double kInsertionOffset = 0.4318;
constexpr double kToolLength = 0.4162;
constexpr double kWristLength = 0.0091;

Isometry3d dh_link_i(const Joints& q, int i) {
  switch (i) {
    case 1:
    case 2:
    case 3: return dh::rcm_link(q, i, kInsertionOffset);
    case 4: return dh::link(0, 0, q[3], kToolLength);
    case 5: return dh::link(-kPi / 2, 0, q[4] - kPi / 2, 0);
    default: return dh::link(-kPi / 2, kWristLength, q[5] - kPi / 2, 0);
  }
}

// URDF joint origin: translation then fixed rpy rotation, both in the parent link frame.
Isometry3d urdf_origin(const Vector3d& xyz, double r, double p, double y) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = rotation_from_euler_xyz(r, p, y);
  t.translation() = xyz * kScaling;
  return t;
}

Isometry3d revolve_z(double q) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = rot_z(q);
  return t;
}

Isometry3d slide_z(double d) {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(0, 0, d);
  return t;
}

}  // namespace

double aligned_yaw(double object_yaw, double start_yaw) {
  const double a = wrap_angle(object_yaw);
  const double b = wrap_angle(object_yaw + kPi);
  return std::abs(wrap_angle(a - start_yaw)) <= std::abs(wrap_angle(b - start_yaw)) ? a : b;
}

double wrap_angle(double angle) {
  double w = std::remainder(angle, 2 * kPi);  // in [-pi, pi]
  return w <= -kPi ? w + 2 * kPi : w;
}

bool within_limits(const Joints& q) {
  for (int i = 0; i < 6; ++i) {
    if (!(q[i] >= kLowerLimits[i] && q[i] <= kUpperLimits[i])) return false;
  }
  return true;
}

Eigen::Isometry3d base_world_pose(ArmSide side) {
  const bool first = side == ArmSide::kPsm1;
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(0.05, first ? 0.24 : -0.24, 0.8524) * kScaling;
  t.linear() = rot_z((first ? -110.0 : -70.0) * kDeg);
  return t;
}

Eigen::Isometry3d rcm_world_pose(ArmSide side) {
  // psm_remote_center_link is fixed to the base with no rotation.
  return base_world_pose(side) * urdf_origin(Vector3d(0, 0.4864, 0), 0, 0, 0);
}

Eigen::Isometry3d dh_forward(const Joints& q, int frame) {
  Isometry3d t = Isometry3d::Identity();
  for (int i = 1; i <= frame; ++i) t = t * dh_link_i(q, i);
  return t;
}

std::optional<Joints> dh_inverse(const Eigen::Isometry3d& target_rcm, const Joints& current) {
  const Vector3d p6 = target_rcm.translation();
  const Matrix3d r6 = target_rcm.linear();
  const Vector3d z6 = r6.col(2);
  // The wrist-yaw axis z5 is perpendicular to both the jaw axis z6 and the line to the RCM
  // (the shaft passes through the RCM), which fixes it up to sign.
  Vector3d n = p6.cross(z6);
  if (n.norm() < 1e-12) {
    // Jaw axis pointing at the RCM: any z5 perpendicular to z6 works; take a stable one.
    n = z6.unitOrthogonal();
  }
  n.normalize();

  std::optional<Joints> best;
  double best_distance = 0.0;
  for (double sign : {1.0, -1.0}) {
    const Vector3d z5 = sign * n;
    const Vector3d x5 = z6.cross(z5);
    const Vector3d p5 = p6 - kWristLength * x5;
    const double length = p5.norm();
    if (length < 1e-12) continue;
    Joints q{};
    q[2] = length + (kInsertionOffset - kToolLength);
    q[0] = std::atan2(p5.x(), -p5.z());
    q[1] = -std::asin(std::clamp(p5.y() / length, -1.0, 1.0));
    const Matrix3d r3 = dh_forward(q, 3).linear();
    const Matrix3d m = r3.transpose() * r6;
    const double sa = -std::sqrt(m(2, 0) * m(2, 0) + m(2, 1) * m(2, 1));
    const double ca = -m(2, 2);
    if (std::abs(sa) < 1e-12) continue;  // wrist singular (q5 = +-90 deg, outside limits anyway)
    q[4] = std::atan2(sa, ca) + kPi / 2;
    q[3] = std::atan2(-m(1, 2) / sa, -m(0, 2) / sa);
    q[5] = std::atan2(m(2, 1) / sa, -m(2, 0) / sa) + kPi / 2;
    for (int i : {0, 1, 3, 4, 5}) q[i] = wrap_angle(q[i]);
    if (!within_limits(q)) continue;
    // Only one sign is usually consistent with the wrist geometry; FK tells which.
    const Isometry3d reached = dh_forward(q);
    if ((reached.translation() - p6).norm() > 1e-9 || (reached.linear() - r6).norm() > 1e-9) continue;
    double distance = 0.0;
    for (int i = 0; i < 6; ++i) distance += (q[i] - current[i]) * (q[i] - current[i]);
    if (!best || distance < best_distance) {
      best = q;
      best_distance = distance;
    }
  }
  return best;
}

LinkPoses urdf_link_poses(const Eigen::Isometry3d& base_world, const Joints& q, double jaw1, double jaw2) {
  constexpr double h = kPi / 2;
  static const Isometry3d o0 = urdf_origin(Vector3d(0, 0.4864, 0), h, -h, 0);
  static const Isometry3d o1 = urdf_origin(Vector3d::Zero(), -h, -h, 0);
  static const Isometry3d o2 = urdf_origin(Vector3d(0, 0.4318, 0), h, 0, 0);
  static const Isometry3d o3 = urdf_origin(Vector3d(0, 0, 0.4162), 0, 0, 0);
  static const Isometry3d o4 = urdf_origin(Vector3d::Zero(), -h, -h, 0);
  static const Isometry3d o5 = urdf_origin(Vector3d(0.0091, 0, 0), -h, -h, 0);
  static const Isometry3d o8 = urdf_origin(Vector3d(0, 0.0102, 0), -h, -h, 0);
  LinkPoses out;
  const Isometry3d l1 = base_world * o0 * revolve_z(q[0]) * o1 * revolve_z(q[1]);
  // The prismatic joint's physical travel is scaled like every other length.
  const Isometry3d l2 = l1 * o2 * slide_z(q[2] * kScaling);
  out.roll = l2 * o3 * revolve_z(q[3]);
  out.pitch = out.roll * o4 * revolve_z(q[4]);
  out.eef = out.pitch * o5 * revolve_z(q[5]);
  out.jaw1 = out.eef * revolve_z(jaw1);
  out.jaw2 = out.eef * revolve_z(jaw2);
  out.tip = out.eef * o8;
  return out;
}

Eigen::Isometry3d world_to_rcm(const Eigen::Isometry3d& rcm_world, const Eigen::Isometry3d& pose_world) {
  Isometry3d local = rcm_world.inverse() * pose_world;
  local.translation() /= kScaling;
  return local;
}

Eigen::Isometry3d rcm_to_world(const Eigen::Isometry3d& rcm_world, const Eigen::Isometry3d& pose_rcm) {
  Isometry3d scaled = pose_rcm;
  scaled.translation() *= kScaling;
  return rcm_world * scaled;
}

Eigen::Vector3d euler_xyz(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return Vector3d(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

Eigen::Matrix3d rotation_from_euler_xyz(double roll, double pitch, double yaw) {
  return (AngleAxisd(yaw, Vector3d::UnitZ()) * AngleAxisd(pitch, Vector3d::UnitY()) *
          AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace dspbench::psm
