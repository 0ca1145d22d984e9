// The grasp of SurRoL's PSM tasks, shared by the one-arm (psm_grasp_env) and two-arm (bipsm_env)
// bases: a collision-free kinematic proxy at each arm's EEF (link 5), the jaw–object contact
// test, and at most one fixed constraint from an arm's proxy to the held object. While an arm
// holds the object, that arm's links and the object ignore each other (see psm_grasp_env.hpp).
// The bases keep the policy: when to stall, activate, hand over or release.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "envs/bullet_world.hpp"
#include "envs/psm_arm.hpp"

namespace dspbench {

class PsmGrip {
 public:
  static constexpr int kNobody = -1;

  // Starts over in `world` (the previous world's constraint must be gone: see clear()).
  void begin(BulletWorld& world);
  // Adds `arm` (index = call order) and its proxy now, so the bodies keep the order in which the
  // bases add them to the world.
  void add_arm(PsmArm& arm, btCollisionShape* dot);
  void set_object(btRigidBody* object) { object_ = object; }

  // Moves the proxies to the EEFs for the next substep (teleported: at once).
  void move_proxies(bool teleport);
  // A contact point of `link` of arm `arm` with the object within `slack` (m; 0: penetrating).
  bool touches(int arm, PsmArm::Link link, double slack) const;

  // The object held by arm `arm` from its current relative pose.
  void attach(int arm);
  // Lets go (nothing when nothing is held) and wakes the object.
  void release();
  // Forgets everything before the world is destroyed (removes the constraint first).
  void clear();

  bool attached() const { return constraint_ != nullptr; }
  int holder() const { return holder_; }

 private:
  void set_link_collisions(int arm, bool enabled);

  BulletWorld* world_ = nullptr;
  std::vector<PsmArm*> arms_;
  std::vector<btRigidBody*> proxies_;
  btRigidBody* object_ = nullptr;
  std::unique_ptr<btTypedConstraint> constraint_;
  int holder_ = kNobody;
};

// Puts `body` at `pose` at rest (also its motion state and interpolation) and wakes it.
void place_body_at_rest(btRigidBody& body, const btTransform& pose);
// Position, orientation and velocities of `body` are all finite.
bool body_state_finite(const btRigidBody& body);
// Appends origin, linear and angular velocity (3 each), then the quaternion x, y, z, w.
void append_body_state(const btRigidBody& body, std::vector<double>& out);

}  // namespace dspbench
