#include "envs/ecm_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "envs/dh.hpp"


namespace dspbench::ecm {
namespace {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

using dh::rot_x;
using dh::rot_z;

constexpr double kInsertionOffset = 0.3822;
constexpr double kToolLength = 0.3829;

Isometry3d dh_link_i(const Joints& q, int i) {
  return i <= 3 ? dh::rcm_link(q, i, kInsertionOffset) : dh::link(0, 0, q[3], kToolLength);
}

}  // namespace

bool within_limits(const Joints& q) {
  for (int i = 0; i < 4; ++i) {
    if (!(q[i] >= kLowerLimits[i] && q[i] <= kUpperLimits[i])) return false;
  }
  return true;
}

Eigen::Isometry3d base_world_pose() {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(-0.05, 0, 1.0024);
  t.linear() = AngleAxisd(30 * kDeg, Vector3d::UnitY()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d rcm_world_pose() {
  Isometry3d o = Isometry3d::Identity();
  o.translation() = Vector3d(0.6126, 0, 0.1016);
  o.linear() = rot_z(-kPi / 2);
  return base_world_pose() * o;
}

Eigen::Isometry3d dh_forward(const Joints& q, int frame) {
  Isometry3d t = Isometry3d::Identity();
  for (int i = 1; i <= frame; ++i) t = t * dh_link_i(q, i);
  return t;
}

Eigen::Isometry3d end_T_tip() {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = rot_z(-kPi / 2);
  t.translation() = Vector3d(0, 0, kTipOffset);
  return t;
}

Joints position_ik(const Eigen::Vector3d& p, double q4) {
  const double length = p.norm();
  Joints q{};
  q[2] = length - (kToolLength - kInsertionOffset);
  q[0] = std::atan2(p.x(), -p.z());
  q[1] = length > 0 ? -std::asin(std::clamp(p.y() / length, -1.0, 1.0)) : 0.0;
  q[3] = q4;
  return q;
}

Eigen::Matrix<double, 6, 4> jacobian(const Joints& q) {
  Eigen::Matrix<double, 6, 4> j;
  const Vector3d p = dh_forward(q, 4).translation();
  Isometry3d t = Isometry3d::Identity();
  for (int i = 1; i <= 4; ++i) {
    t = t * dh_link_i(q, i);
    const Vector3d z = t.linear().col(2);
    if (i == 3) {
      j.col(i - 1) << z, Vector3d::Zero();
    } else {
      j.col(i - 1) << z.cross(p - t.translation()), z;
    }
  }
  return j;
}

double roll_error(const Eigen::Matrix3d& r1, const Eigen::Matrix3d& r2) {
  const double x = r1(0, 0) * r2(1, 0) - r1(1, 0) * r2(0, 0) + r1(0, 1) * r2(1, 1) - r1(1, 1) * r2(0, 1);
  const double y = r1(0, 0) * r2(1, 1) - r1(1, 0) * r2(0, 1) - r1(0, 1) * r2(1, 0) + r1(1, 1) * r2(0, 0);
  if (x == 0.0 && y == 0.0) return 0.0;
  return std::atan(x / y);  // atan, not atan2, as SurRoL (y = 0 gives +-pi/2)
}

Eigen::Vector4d cvc_joint_rates(const Joints& q, const Eigen::Vector3d& v, double wz) {
  const Matrix3d e_r_c = rot_z(-kPi / 2);
  const double d = kTipOffset;
  Eigen::Matrix<double, 3, 4> jd0;
  jd0 << 0, 0, d, 0, 0, -d, 0, 0, 1, 0, 0, 0;
  Eigen::Matrix<double, 3, 4> je0;
  je0 << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix<double, 3, 4> jd = e_r_c * jd0;
  const Eigen::Matrix<double, 3, 4> je = e_r_c * je0;
  const Eigen::Matrix<double, 4, 3> jd_pinv = pinv(jd);
  const Eigen::Vector4d u = jd_pinv * v + (Eigen::Matrix4d::Identity() - jd_pinv * jd) * pinv(je) * Vector3d(0, 0, wz);
  Eigen::Matrix<double, 6, 1> ev;
  ev << 0, 0, u[0], u[1], u[2], u[3];
  const Matrix3d r = dh_forward(q, 4).linear();
  Eigen::Matrix<double, 6, 1> bv;
  bv << -r * ev.head<3>(), -r * ev.tail<3>();
  const Eigen::Matrix<double, 6, 4> j = jacobian(q);
  return pinv(j) * bv;
}

Camera Camera::from_links(const Eigen::Isometry3d& end_world, const Eigen::Isometry3d& tip_world) {
  Camera c;
  c.eye = end_world.translation();
  c.forward = (tip_world.translation() - c.eye).normalized();
  c.right = c.forward.cross(Vector3d(end_world.linear().col(0))).normalized();
  c.up = c.right.cross(c.forward);
  return c;
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& point_world, double* depth) const {
  const Vector3d d = point_world - eye;
  double z = forward.dot(d);
  if (depth) *depth = z;
  if (z == 0.0) z = 1e-12;
  return Eigen::Vector2d(right.dot(d) / (z * kTanHalfFov), -up.dot(d) / (z * kTanHalfFov));
}

double misorientation(const Eigen::Isometry3d& tip, const Eigen::Isometry3d& reference) {
  const Vector3d axis = tip.linear().col(2);
  const Vector3d origin = tip.translation();
  // Optical axis meets z = 0 (the camera always looks down in MisOrient's joint range).
  const double t = std::abs(axis.z()) > 1e-12 ? -origin.z() / axis.z() : 0.0;
  const Vector3d p0 = origin + t * axis;
  const std::array<Vector3d, 3> points = {p0, p0 + Vector3d(0.1, 0, 0), p0 + Vector3d(0, 0.1, 0)};
  // Pinhole image coordinates; the focal length and the u/v flips cancel in the rotation angle
  // (both cameras flip), so only the relative geometry is kept.
  auto image = [&](const Isometry3d& cam, double focal, const Vector3d& p) {
    const Vector3d local = cam.inverse() * p;
    return Eigen::Vector2d(focal * local.x() / local.z(), focal * local.y() / local.z());
  };
  const double f_current = 256.0 / std::tan(30 * kDeg);
  const double f_reference = 960.0 / std::tan(60 * kDeg);
  Eigen::Matrix2d x, y;
  const Eigen::Vector2d u0 = image(tip, f_current, points[0]);
  const Eigen::Vector2d r0 = image(reference, f_reference, points[0]);
  for (int k = 0; k < 2; ++k) {
    x.col(k) = image(tip, f_current, points[k + 1]) - u0;
    y.col(k) = image(reference, f_reference, points[k + 1]) - r0;
  }
  const Eigen::Matrix2d a = y * x.inverse();
  return -std::atan2(a(1, 0) - a(0, 1), a(0, 0) + a(1, 1));
}

}  // namespace dspbench::ecm
