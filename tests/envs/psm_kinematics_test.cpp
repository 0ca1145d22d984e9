#include "envs/psm_kinematics.hpp"

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace dspbench::psm {
namespace {

Joints random_joints(Rng& rng) {
  Joints q{};
  for (int i = 0; i < 6; ++i) q[i] = rng.uniform(kLowerLimits[i], kUpperLimits[i]);
  // Keep the insertion away from 0, where the wrist sits on the RCM and the shaft direction is lost.
  q[2] = rng.uniform(0.03, 0.24);
  q[3] = wrap_angle(q[3]);
  return q;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() + (a.linear() - b.linear()).norm();
}

TEST(PsmKinematics, IkInvertsFkOnRandomReachablePoses) {
  Rng rng(7);
  int solved = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Joints q = random_joints(rng);
    const Eigen::Isometry3d target = dh_forward(q);
    const auto solution = dh_inverse(target, q);
    ASSERT_TRUE(solution.has_value()) << "trial " << trial;
    EXPECT_LT(pose_error(dh_forward(*solution), target), 1e-9);
    // Started from the generating joints, the nearest candidate is the generating one.
    for (int i = 0; i < 6; ++i) EXPECT_NEAR((*solution)[i], q[i], 1e-8) << "joint " << i;
    ++solved;
  }
  EXPECT_EQ(solved, 2000);
}

TEST(PsmKinematics, IkRespectsJointLimits) {
  Rng rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    Joints q = random_joints(rng);
    q[4] = rng.uniform(-1.5, 1.5);  // wrist pitch partly beyond +-80 deg
    const auto solution = dh_inverse(dh_forward(q), Joints{});
    if (solution) {
      EXPECT_TRUE(within_limits(*solution));
      EXPECT_LT(pose_error(dh_forward(*solution), dh_forward(q)), 1e-9);
    }
  }
  // A target far out of reach (2 m from the RCM) has no admissible solution.
  Eigen::Isometry3d far = dh_forward(Joints{0, 0, 0.1, 0, 0, 0});
  far.translation() = Eigen::Vector3d(0, 0, -2.0);
  EXPECT_FALSE(dh_inverse(far, Joints{}).has_value());
}

TEST(PsmKinematics, UrdfChainMatchesDhAtEndEffector) {
  Rng rng(3);
  for (ArmSide side : {ArmSide::kPsm1, ArmSide::kPsm2}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Joints q = random_joints(rng);
      const LinkPoses links = urdf_link_poses(base_world_pose(side), q, 0, 0);
      const Eigen::Isometry3d dh = rcm_to_world(rcm_world_pose(side), dh_forward(q));
      EXPECT_LT(pose_error(links.eef, dh), 1e-9);
      // The tool tip sits 0.051 world along the EEF +y axis (the jaw direction).
      const Eigen::Vector3d tip = links.eef.translation() + 0.0102 * kScaling * links.eef.linear().col(1);
      EXPECT_LT((links.tip.translation() - tip).norm(), 1e-12);
    }
  }
}

TEST(PsmKinematics, RcmPoseMatchesSpec) {
  EXPECT_LT((rcm_world_pose(ArmSide::kPsm1).translation() - Eigen::Vector3d(2.5353, 0.3682, 4.262)).norm(), 1e-4);
  EXPECT_LT((rcm_world_pose(ArmSide::kPsm2).translation() - Eigen::Vector3d(2.5353, -0.3682, 4.262)).norm(), 1e-4);
}

TEST(PsmKinematics, EulerMatchesPyBulletConvention) {
  const Eigen::Matrix3d r = rotation_from_euler_xyz(-kPi / 2, 0.0, kPi / 2);
  // Quaternion (0.5, 0.5, -0.5, -0.5) in PyBullet's (x, y, z, w) order.
  const Eigen::Quaterniond quat(-0.5, 0.5, 0.5, -0.5);
  EXPECT_LT((r - quat.toRotationMatrix()).norm(), 1e-12);
  const Eigen::Vector3d e = euler_xyz(rotation_from_euler_xyz(0.3, -0.4, 2.0));
  EXPECT_NEAR(e.x(), 0.3, 1e-12);
  EXPECT_NEAR(e.y(), -0.4, 1e-12);
  EXPECT_NEAR(e.z(), 2.0, 1e-12);
}

TEST(PsmKinematics, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
}

}  // namespace
}  // namespace dspbench::psm
