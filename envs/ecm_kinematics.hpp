// ECM (endoscope camera manipulator) kinematics and camera model as SurRoL models them (§10A).
//
// The ECM is loaded with globalScaling 1, so everything here is in real metres. The arm is
// described by its modified-DH chain with the remote centre of motion (RCM) as base; DH frame 4
// is the URDF "end" link (the camera eye) and the "tip" link sits 2 cm further along z4.
#pragma once

#include <array>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace dspbench::ecm {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

// q1 yaw, q2 pitch, q3 insertion (m), q4 camera roll.
using Joints = std::array<double, 4>;

// SurRoL's own limits; the roll is unlimited there (only the URDF limits it).
inline constexpr Joints kLowerLimits = {-90 * kDeg, -45 * kDeg, -0.01, -std::numeric_limits<double>::infinity()};
inline constexpr Joints kUpperLimits = {90 * kDeg, 66.4 * kDeg, 0.254, std::numeric_limits<double>::infinity()};
// Distance from the end (eye) to the tip (look-at point) along z4.
inline constexpr double kTipOffset = 0.02;

bool within_limits(const Joints& q);

Eigen::Isometry3d base_world_pose();
// RCM frame (the DH base) in the world: (0.5313, 0, 0.7841), axes x = -y_w, z = (0.5, 0, 0.866).
Eigen::Isometry3d rcm_world_pose();

// DH frame `frame` (1..4) relative to the RCM frame. Frame 4 = the end (camera eye) link.
Eigen::Isometry3d dh_forward(const Joints& q, int frame = 4);
// Tip link relative to frame 4: 2 cm along z, rotated -90 deg about z (tool_T_tip).
Eigen::Isometry3d end_T_tip();

// Closed-form position-only IK of the end point (RCM frame); the roll q4 is passed through.
// Returns the joints without checking limits (the caller drops out-of-limit commands).
Joints position_ik(const Eigen::Vector3d& end_rcm, double q4);

// 6x4 geometric Jacobian of frame 4's origin in the RCM frame, rows (v, w).
Eigen::Matrix<double, 6, 4> jacobian(const Joints& q);

// Moore-Penrose pseudo-inverse (SVD, singular values below 1e-12 of the largest dropped).
// Fixed sizes only: no heap, and no dynamic-size GEMM kernels.
template <int Rows, int Cols>
Eigen::Matrix<double, Cols, Rows> pinv(const Eigen::Matrix<double, Rows, Cols>& m) {
  Eigen::JacobiSVD<Eigen::Matrix<double, Rows, Cols>> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  const double cutoff = 1e-12 * s[0];
  Eigen::Matrix<double, Cols, Rows> sigma_inv = Eigen::Matrix<double, Cols, Rows>::Zero();
  for (int i = 0; i < s.size(); ++i) {
    if (s[i] > cutoff) sigma_inv(i, i) = 1.0 / s[i];
  }
  return svd.matrixV() * sigma_inv * svd.matrixU().transpose();
}

// §10A.4 step 1: roll error between the reference camera rotation R1 and the current R2.
double roll_error(const Eigen::Matrix3d& r1, const Eigen::Matrix3d& r2);
// §10A.4 steps 2-4: joint velocity for a camera velocity v (already x0.01) and roll rate wz.
Eigen::Vector4d cvc_joint_rates(const Joints& q, const Eigen::Vector3d& v, double wz);

// OpenGL-style look-at camera: eye = end position, look at the tip, up = end x axis;
// vertical FoV 60 deg, aspect 1.
struct Camera {
  Eigen::Vector3d eye, forward, right, up;
  static Camera from_links(const Eigen::Isometry3d& end_world, const Eigen::Isometry3d& tip_world);
  // Normalised image coordinates c = (x_ndc, -y_ndc) (column right, row down, centre 0,
  // image edges +-1) and the depth along the optical axis. Perspective divide by the signed depth,
  // as OpenGL does, so points behind the eye mirror.
  Eigen::Vector2d project(const Eigen::Vector3d& point_world, double* depth = nullptr) const;
};
inline constexpr double kTanHalfFov = 0.57735026918962576451;  // tan 30 deg

// §10C misorientation of camera (tip) pose T against the reference T0: rotation angle of the
// polar factor of the affine map between the two views of the plane z = 0.
double misorientation(const Eigen::Isometry3d& tip_world, const Eigen::Isometry3d& reference_tip_world);

}  // namespace dspbench::ecm
