// Modified (Craig) Denavit–Hartenberg transforms shared by the PSM and ECM kinematics.
#pragma once

#include <Eigen/Geometry>

namespace dspbench::dh {

inline Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
inline Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Link transform Rx(alpha)·Tx(a)·Rz(theta)·Tz(d): Rx(alpha)·Tx(a) leaves the x offset unchanged,
// Tz(d) acts along the rotated z.
inline Eigen::Isometry3d link(double alpha, double a, double theta, double d) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot_x(alpha) * rot_z(theta);
  t.translation() = Eigen::Vector3d(a, 0, 0) + t.linear() * Eigen::Vector3d(0, 0, d);
  return t;
}

// Links 1-3 of every da Vinci arm (PSM and ECM alike): outer yaw, outer pitch about the remote
// centre of motion, then the insertion, whose zero lies `insertion_offset` from the RCM. `q` holds
// the arm's joints, these three first.
template <class Joints>
Eigen::Isometry3d rcm_link(const Joints& q, int i, double insertion_offset) {
  constexpr double kPi = 3.14159265358979323846;
  switch (i) {
    case 1: return link(kPi / 2, 0, q[0] + kPi / 2, 0);
    case 2: return link(-kPi / 2, 0, q[1] - kPi / 2, 0);
    default: return link(kPi / 2, 0, 0, q[2] - insertion_offset);
  }
}

}  // namespace dspbench::dh
