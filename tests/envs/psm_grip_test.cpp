#include "envs/psm_grip.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "envs/psm_kinematics.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

// One arm and a small box beside its EEF, as the grasp bases build them.
struct GripScene {
  BulletWorld world;
  PsmArm arm{world, psm::ArmSide::kPsm1,
             Workspace{Eigen::Vector3d(0.50, -0.05, 0.685) * psm::kScaling, Eigen::Vector3d(0.60, 0.05, 0.755) * psm::kScaling},
             PsmArm::RotationMode::kYaw};
  btRigidBody* box = nullptr;
  PsmGrip grip;

  GripScene() {
    btCollisionShape* shape = world.own(std::make_unique<btBoxShape>(btVector3(0.01, 0.01, 0.01)));
    btTransform pose = to_bt(arm.eef_pose());
    pose.setOrigin(pose.getOrigin() + btVector3(0, 0, -0.05));
    box = world.add_dynamic(shape, 0.01, pose, 1.0);
    grip.begin(world);
    grip.add_arm(arm, world.own(std::make_unique<btSphereShape>(btScalar(0.001))));
    grip.set_object(box);
  }
};

TEST(PsmGrip, HoldsOneAtATimeAndReleasesToFreeFall) {
  GripScene s;
  EXPECT_FALSE(s.grip.attached());
  EXPECT_EQ(s.grip.holder(), PsmGrip::kNobody);
  const btVector3 start = s.box->getWorldTransform().getOrigin();
  s.grip.attach(0);
  EXPECT_TRUE(s.grip.attached());
  EXPECT_EQ(s.grip.holder(), 0);
  EXPECT_NE(testing::error_text([&] { s.grip.attach(0); }).find("already held by arm 0"), std::string::npos);
  // Held: the box stays with the (motionless) arm instead of falling.
  for (int i = 0; i < 60; ++i) {
    s.grip.move_proxies(false);
    s.world.step();
  }
  EXPECT_NEAR(s.box->getWorldTransform().getOrigin().z(), start.z(), 1e-3);
  s.grip.release();
  EXPECT_FALSE(s.grip.attached());
  EXPECT_EQ(s.grip.holder(), PsmGrip::kNobody);
  for (int i = 0; i < 60; ++i) s.world.step();
  EXPECT_LT(s.box->getWorldTransform().getOrigin().z(), start.z() - 0.01);
  s.grip.release();  // nothing held: nothing happens
  EXPECT_FALSE(s.grip.attached());
}

TEST(PsmGrip, ANewWorldNeedsTheOldConstraintCleared) {
  GripScene s;
  s.grip.attach(0);
  EXPECT_NE(testing::error_text([&] { s.grip.begin(s.world); }).find("previous world's constraint was not cleared"),
            std::string::npos);
  s.grip.clear();
  EXPECT_FALSE(s.grip.attached());
  EXPECT_EQ(testing::error_text([&] { s.grip.begin(s.world); }), "(no error)");
}

TEST(PsmGrip, PlacedBodiesRestAndStatesAreChecked) {
  GripScene s;
  s.box->setLinearVelocity(btVector3(1, 2, 3));
  btTransform pose = btTransform::getIdentity();
  pose.setOrigin(btVector3(0.1, 0.2, 0.3));
  place_body_at_rest(*s.box, pose);
  std::vector<double> state;
  append_body_state(*s.box, state);
  ASSERT_EQ(state.size(), 13u);
  EXPECT_DOUBLE_EQ(state[0], btScalar(0.1));
  EXPECT_DOUBLE_EQ(state[3], 0.0);  // at rest
  EXPECT_DOUBLE_EQ(state[12], 1.0);  // identity quaternion w
  EXPECT_TRUE(body_state_finite(*s.box));
  s.box->setAngularVelocity(btVector3(0, std::nan(""), 0));
  EXPECT_FALSE(body_state_finite(*s.box));
}

}  // namespace
}  // namespace dspbench
