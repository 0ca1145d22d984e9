// Owner of one Bullet dynamics world and everything in it.
//
// Environments rebuild a BulletWorld on every reset, so no solver warm-start, pair cache or
// body id survives from one episode into the next. Destruction order matters in Bullet (the
// world must release its broadphase proxies before bodies, broadphase and dispatcher die),
// so it is handled here once.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <btBulletDynamicsCommon.h>

namespace dspbench {

class BulletWorld {
 public:
  // Every SurRoL task steps PyBullet at its default 1/240 s.
  static constexpr double kTimeStep = 1.0 / 240.0;

  BulletWorld();
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  btDiscreteDynamicsWorld& world() { return *world_; }
  const btDiscreteDynamicsWorld& world() const { return *world_; }

  // Takes ownership of a shape that bodies created below will reference.
  btCollisionShape* own(std::unique_ptr<btCollisionShape> shape);
  // Fixed body (mass 0). `pose` is the shape's world transform.
  btRigidBody* add_static(btCollisionShape* shape, const btTransform& pose, double friction);
  // Dynamic body; `pose` is its centre-of-mass frame. Inertia from the shape, as PyBullet does.
  btRigidBody* add_dynamic(btCollisionShape* shape, double mass, const btTransform& pose, double friction);
  // Kinematic body posed by the caller each substep (robot links); Bullet derives its velocity
  // from the pose change so contacts with dynamic bodies see a moving surface.
  btRigidBody* add_kinematic(btCollisionShape* shape, const btTransform& pose, double friction);

  // One fixed 1/240 s step.
  void step();

 private:
  btRigidBody* add_body(btCollisionShape* shape, double mass, const btTransform& pose, double friction,
                        bool kinematic);

  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
};

// Conversions between Eigen (double) and Bullet (its btScalar, float in Debian's build).
btTransform to_bt(const Eigen::Isometry3d& pose);
Eigen::Isometry3d from_bt(const btTransform& pose);
inline btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z())); }
inline Eigen::Vector3d from_bt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

}  // namespace dspbench
