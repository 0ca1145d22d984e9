#include "envs/psm_grip.hpp"

#include <cmath>

#include "core/error.hpp"

namespace dspbench {

void PsmGrip::begin(BulletWorld& world) {
  DSP_DEMAND(constraint_ == nullptr, "PsmGrip::begin: the previous world's constraint was not cleared");
  world_ = &world;
  arms_.clear();
  proxies_.clear();
  object_ = nullptr;
  holder_ = kNobody;
}

void PsmGrip::add_arm(PsmArm& arm, btCollisionShape* dot) {
  DSP_DEMAND(world_ != nullptr, "PsmGrip::add_arm before begin()");
  // Kinematic, no collision response, in no broadphase group.
  btRigidBody* proxy = world_->add_kinematic(dot, to_bt(arm.eef_pose()), 0.0);
  world_->world().removeRigidBody(proxy);
  proxy->setCollisionFlags(proxy->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
  world_->world().addRigidBody(proxy, 0, 0);
  arms_.push_back(&arm);
  proxies_.push_back(proxy);
}

void PsmGrip::move_proxies(bool teleport) {
  for (size_t i = 0; i < arms_.size(); ++i) {
    const btTransform pose = to_bt(arms_[i]->eef_pose());
    proxies_[i]->getMotionState()->setWorldTransform(pose);
    if (teleport) {
      proxies_[i]->setWorldTransform(pose);
      proxies_[i]->setInterpolationWorldTransform(pose);
    }
  }
}

bool PsmGrip::touches(int arm, PsmArm::Link link, double slack) const {
  const btCollisionObject* body = arms_[arm]->collision_body(link);
  btDispatcher* dispatcher = world_->world().getDispatcher();
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == body && m->getBody1() == object_) || (m->getBody0() == object_ && m->getBody1() == body);
    if (!pair) continue;
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() <= slack) return true;
    }
  }
  return false;
}

void PsmGrip::attach(int arm) {
  DSP_DEMAND(constraint_ == nullptr, "PsmGrip::attach: the object is already held by arm " << holder_);
  holder_ = arm;
  const btTransform in_proxy = to_bt(arms_[arm]->eef_pose()).inverse() * object_->getWorldTransform();
  // A held object is alone in its simulation island (kinematic bodies do not join islands), so
  // Bullet would put it to sleep after 2 s of slow motion and it would hang in the air.
  object_->forceActivationState(DISABLE_DEACTIVATION);
  constraint_ = std::make_unique<btFixedConstraint>(*proxies_[arm], *object_, in_proxy, btTransform::getIdentity());
  world_->world().addConstraint(constraint_.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  set_link_collisions(arm, false);
}

void PsmGrip::set_link_collisions(int arm, bool enabled) {
  for (int i = 0; i < PsmArm::kNumCollisionLinks; ++i) {
    btRigidBody* link = arms_[arm]->collision_body(PsmArm::Link(i));
    link->setIgnoreCollisionCheck(object_, !enabled);
    object_->setIgnoreCollisionCheck(link, !enabled);
  }
  if (!enabled) {
    // Drop the existing jaw-object manifolds too (their stale points would still be solved); the
    // object's other pairs get fresh algorithms at the next collision pass, before the solver.
    world_->world().getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(object_->getBroadphaseHandle(),
                                                                                   world_->world().getDispatcher());
  }
}

void PsmGrip::release() {
  if (constraint_) {
    world_->world().removeConstraint(constraint_.get());
    constraint_.reset();
    set_link_collisions(holder_, true);
    object_->forceActivationState(ACTIVE_TAG);
    object_->activate(true);
  }
  holder_ = kNobody;
}

void PsmGrip::clear() {
  if (constraint_) {
    world_->world().removeConstraint(constraint_.get());
    constraint_.reset();
  }
  world_ = nullptr;
  arms_.clear();
  proxies_.clear();
  object_ = nullptr;
  holder_ = kNobody;
}

void place_body_at_rest(btRigidBody& body, const btTransform& pose) {
  body.setWorldTransform(pose);
  body.setInterpolationWorldTransform(pose);
  body.getMotionState()->setWorldTransform(pose);
  body.setLinearVelocity(btVector3(0, 0, 0));
  body.setAngularVelocity(btVector3(0, 0, 0));
  body.activate(true);
}

bool body_state_finite(const btRigidBody& body) {
  const btTransform& t = body.getWorldTransform();
  const btQuaternion q = t.getRotation();
  const btVector3& p = t.getOrigin();
  const btVector3& v = body.getLinearVelocity();
  const btVector3& w = body.getAngularVelocity();
  for (double value : {double(p.x()), double(p.y()), double(p.z()), double(q.x()), double(q.y()), double(q.z()),
                       double(q.w()), double(v.x()), double(v.y()), double(v.z()), double(w.x()), double(w.y()),
                       double(w.z())}) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

void append_body_state(const btRigidBody& body, std::vector<double>& out) {
  const btTransform& t = body.getWorldTransform();
  const btQuaternion q = t.getRotation();
  for (const btVector3& v : {t.getOrigin(), body.getLinearVelocity(), body.getAngularVelocity()}) {
    out.insert(out.end(), {double(v.x()), double(v.y()), double(v.z())});
  }
  out.insert(out.end(), {double(q.x()), double(q.y()), double(q.z()), double(q.w())});
}

}  // namespace dspbench
