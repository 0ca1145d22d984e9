#include "envs/psm_arm.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Isometry3d offset(double x, double y, double z) {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(x, y, z);
  return t;
}

// EEF displacement per unit action: 1 cm real.
constexpr double kStepPerUnit = 0.01 * psm::kScaling;
constexpr double kYawPerUnit = 30.0 * psm::kDeg;
constexpr double kPitchPerUnit = 15.0 * psm::kDeg;

}  // namespace

PsmArm::PsmArm(BulletWorld& world, psm::ArmSide side, const Workspace& workspace, RotationMode mode)
    : world_(world),
      side_(side),
      workspace_(workspace),
      mode_(mode),
      base_world_(psm::base_world_pose(side)),
      rcm_world_(psm::rcm_world_pose(side)) {
  const double s = psm::kScaling;
  // Primitive stand-ins for the URDF meshes (§2.2), world units.
  shape_offsets_[kToolRoll] = offset(0, 0, -0.0036 * s);
  shape_offsets_[kToolPitch] = offset(0.0041 * s, 0, 0);
  shape_offsets_[kJaw1] = offset(0.0007 * s, 0.0051 * s, 0);
  shape_offsets_[kJaw2] = offset(-0.0007 * s, 0.0051 * s, 0);
  btCollisionShape* roll = world.own(std::make_unique<btCylinderShapeZ>(
      btVector3(btScalar(0.00416 * s), btScalar(0.00416 * s), btScalar(0.0055 * s))));
  btCollisionShape* pitch =
      world.own(std::make_unique<btBoxShape>(btVector3(btScalar(0.0065 * s), btScalar(0.0032 * s), btScalar(0.004 * s))));
  btCollisionShape* jaw =
      world.own(std::make_unique<btBoxShape>(btVector3(btScalar(0.0007 * s), btScalar(0.0051 * s), btScalar(0.0009 * s))));
  update_links();
  const btTransform start = btTransform::getIdentity();
  bodies_[kToolRoll] = world.add_kinematic(roll, start, 0.5);
  bodies_[kToolPitch] = world.add_kinematic(pitch, start, 0.5);
  bodies_[kJaw1] = world.add_kinematic(jaw, start, 1.0);
  bodies_[kJaw2] = world.add_kinematic(jaw, start, 1.0);
  place_bodies(true);
}

void PsmArm::reset_to_pose(const Eigen::Isometry3d& pose_world) {
  const auto q = psm::dh_inverse(psm::world_to_rcm(rcm_world_, pose_world), psm::Joints{});
  DSP_DEMAND(q.has_value(), "PSM initial pose at (" << pose_world.translation().transpose()
                                                    << ") is outside the reachable joint limits");
  reset_joints(*q);
}

void PsmArm::reset_joints(const psm::Joints& q) {
  q_ = q;
  q_target_ = q;
  update_links();
  place_bodies(true);
}

bool PsmArm::command_pose(const Eigen::Isometry3d& pose_world) {
  const auto q = psm::dh_inverse(psm::world_to_rcm(rcm_world_, pose_world), q_);
  if (!q) return false;  // SurRoL drops the whole command and keeps the old targets
  q_target_ = *q;
  return true;
}

void PsmArm::command_jaw(double angle) {
  jaw_target_ = {-angle / 2, angle / 2};
}

bool PsmArm::apply_action(const double* action) {
  // Clip box: the workspace widened by 2 cm in x/y and 8 cm above (world units, §3.2).
  const Vector3d low = workspace_.low - Vector3d(0.02, 0.02, 0.0);
  const Vector3d high = workspace_.high + Vector3d(0.02, 0.02, 0.08);
  Vector3d position = eef_position();
  for (int i = 0; i < 3; ++i) position[i] = std::clamp(position[i] + action[i] * kStepPerUnit, low[i], high[i]);

  const Vector3d euler = psm::euler_xyz(links_.eef.linear());
  Isometry3d target = Isometry3d::Identity();
  if (mode_ == RotationMode::kYaw) {
    // Jaws point straight down; only the yaw about world z is free.
    target.linear() = psm::rotation_from_euler_xyz(-90 * psm::kDeg, 0, psm::wrap_angle(euler.z() + action[3] * kYawPerUnit));
  } else {
    const double pitch = std::clamp(psm::wrap_angle(euler.y() + action[3] * kPitchPerUnit), -90 * psm::kDeg, 90 * psm::kDeg);
    target.linear() = side_ == psm::ArmSide::kPsm1 ? psm::rotation_from_euler_xyz(0, pitch, -90 * psm::kDeg)
                                                   : psm::rotation_from_euler_xyz(-180 * psm::kDeg, pitch, 90 * psm::kDeg);
  }
  target.translation() = position;
  const bool moved = command_pose(target);
  command_jaw(action[4] < 0 ? 0.0 : kJawOpenAngle);
  return moved;
}

void PsmArm::substep() {
  for (int i = 0; i < 6; ++i) q_[i] += kMotorGain * (q_target_[i] - q_[i]);
  for (int i = 0; i < 2; ++i) jaw_[i] += kMotorGain * (jaw_target_[i] - jaw_[i]);
  update_links();
  place_bodies(false);
}

void PsmArm::update_links() { links_ = psm::urdf_link_poses(base_world_, q_, jaw_[0], jaw_[1]); }

void PsmArm::place_bodies(bool teleport) {
  const std::array<const Isometry3d*, kNumCollisionLinks> frames = {&links_.roll, &links_.pitch, &links_.jaw1,
                                                                    &links_.jaw2};
  for (int i = 0; i < kNumCollisionLinks; ++i) {
    const btTransform pose = to_bt(*frames[i] * shape_offsets_[i]);
    btRigidBody* body = bodies_[i];
    // Bullet reads a kinematic body's pose from its motion state at the next step and turns
    // the change into a velocity; a teleport also resets the previous pose so that velocity is 0.
    body->getMotionState()->setWorldTransform(pose);
    if (teleport) {
      body->setWorldTransform(pose);
      body->setInterpolationWorldTransform(pose);
      body->setLinearVelocity(btVector3(0, 0, 0));
      body->setAngularVelocity(btVector3(0, 0, 0));
    }
  }
}

bool PsmArm::link_touches(Link link, const btCollisionObject* object) const {
  const btCollisionObject* body = bodies_[link];
  btDispatcher* dispatcher = world_.world().getDispatcher();
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == body && m->getBody1() == object) || (m->getBody0() == object && m->getBody1() == body);
    if (!pair) continue;
    // PyBullet's getContactPoints reports points within the contact threshold, i.e. distance <= 0.
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() <= 0) return true;
    }
  }
  return false;
}

void PsmArm::write_observation(double* out7) const {
  const Vector3d p = eef_position();
  const Vector3d e = psm::euler_xyz(links_.eef.linear());
  for (int i = 0; i < 3; ++i) {
    out7[i] = p[i];
    out7[3 + i] = e[i];
  }
  out7[6] = jaw_angle();
}

void PsmArm::append_state(std::vector<double>& out) const {
  out.insert(out.end(), q_.begin(), q_.end());
  out.insert(out.end(), q_target_.begin(), q_target_.end());
  out.insert(out.end(), jaw_.begin(), jaw_.end());
  out.insert(out.end(), jaw_target_.begin(), jaw_target_.end());
}

}  // namespace dspbench
