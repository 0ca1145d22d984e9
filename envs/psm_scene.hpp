// Scene pieces shared by the PSM tasks, rebuilt from SurRoL's URDFs as primitives (§3.1, §11).
// Every length is in world units (SurRoL's globalScaling 5 already applied).
#pragma once

#include <Eigen/Geometry>

#include "envs/bullet_world.hpp"

namespace dspbench::scene {

// The fixed operating table; its top is at z = 3.38.
void add_table(BulletWorld& world);

// The fixed tray (floor and four walls) with its origin at `origin`, optionally with the foam
// pad NeedleReach and NeedlePick use. Returns the z of the surface objects rest on.
double add_tray(BulletWorld& world, const Eigen::Vector3d& origin, bool with_pad);

// The 40 mm suture needle: a semicircular wire of radius 0.1 in its base xy-plane (arc on the
// base's -x side). The body's frame is its centre of mass, which sits off the base origin.
struct Needle {
  btRigidBody* body = nullptr;
  // Base (URDF link) frame expressed in the centre-of-mass frame.
  Eigen::Isometry3d base_in_com = Eigen::Isometry3d::Identity();

  Eigen::Isometry3d com_pose() const;
  Eigen::Isometry3d base_pose() const { return com_pose() * base_in_com; }
  // Waypoint links of the needle URDF: 0 base origin, 1 apex, 2..5 along the arc.
  Eigen::Isometry3d waypoint_pose(int index) const;
};
// Spawns the needle with its base frame at `base_pose`.
Needle add_needle(BulletWorld& world, const Eigen::Isometry3d& base_pose);

// The PegTransfer block (§11) as a compound of six convex prisms, owned by `world`; its frame
// is the prism's centre.
btCollisionShape* make_peg_block_shape(BulletWorld& world);

}  // namespace dspbench::scene
