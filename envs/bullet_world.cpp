#include "envs/bullet_world.hpp"

#include <Eigen/Geometry>

namespace dspbench {

BulletWorld::BulletWorld()
    : config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
      world_(std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                       config_.get())) {
  world_->setGravity(btVector3(0, 0, btScalar(-9.81)));
  // PyBullet's physics-server defaults (numSolverIterations 50, solverResidualThreshold 1e-7;
  // recalled from PyBullet, not re-checked against its source here) rather than Bullet's 10:
  // with 10 iterations a pushed needle keeps creeping over the pad.
  world_->getSolverInfo().m_numIterations = 50;
  world_->getSolverInfo().m_leastSquaresResidualThreshold = btScalar(1e-7);
}

BulletWorld::~BulletWorld() {
  for (auto& body : bodies_) world_->removeRigidBody(body.get());
  world_.reset();
}

btCollisionShape* BulletWorld::own(std::unique_ptr<btCollisionShape> shape) {
  shapes_.push_back(std::move(shape));
  return shapes_.back().get();
}

btRigidBody* BulletWorld::add_body(btCollisionShape* shape, double mass, const btTransform& pose, double friction,
                                   bool kinematic) {
  btVector3 inertia(0, 0, 0);
  if (mass > 0) shape->calculateLocalInertia(btScalar(mass), inertia);
  motion_states_.push_back(std::make_unique<btDefaultMotionState>(pose));
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass), motion_states_.back().get(), shape, inertia);
  info.m_friction = btScalar(friction);
  bodies_.push_back(std::make_unique<btRigidBody>(info));
  btRigidBody* body = bodies_.back().get();
  if (kinematic) {
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    body->setActivationState(DISABLE_DEACTIVATION);
  }
  world_->addRigidBody(body);
  return body;
}

btRigidBody* BulletWorld::add_static(btCollisionShape* shape, const btTransform& pose, double friction) {
  return add_body(shape, 0.0, pose, friction, false);
}

btRigidBody* BulletWorld::add_dynamic(btCollisionShape* shape, double mass, const btTransform& pose,
                                      double friction) {
  return add_body(shape, mass, pose, friction, false);
}

btRigidBody* BulletWorld::add_kinematic(btCollisionShape* shape, const btTransform& pose, double friction) {
  return add_body(shape, 0.0, pose, friction, true);
}

void BulletWorld::step() {
  // maxSubSteps = 0: exactly one internal step of kTimeStep, no interpolation state carried over.
  world_->stepSimulation(btScalar(kTimeStep), 0);
}

btTransform to_bt(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  btMatrix3x3 basis(btScalar(r(0, 0)), btScalar(r(0, 1)), btScalar(r(0, 2)), btScalar(r(1, 0)), btScalar(r(1, 1)),
                    btScalar(r(1, 2)), btScalar(r(2, 0)), btScalar(r(2, 1)), btScalar(r(2, 2)));
  return btTransform(basis, to_bt(Eigen::Vector3d(pose.translation())));
}

Eigen::Isometry3d from_bt(const btTransform& pose) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = pose.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = b[i][j];
  out.translation() = from_bt(pose.getOrigin());
  return out;
}

}  // namespace dspbench
