#include "envs/psm_scene.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include "core/error.hpp"
#include "envs/psm_kinematics.hpp"

namespace dspbench::scene {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr double S = psm::kScaling;
constexpr double kObjectFriction = 1.0;  // lateral_friction of table, trays and objects

void add_fixed_box(BulletWorld& world, const Vector3d& size, const Vector3d& centre) {
  btCollisionShape* shape = world.own(std::make_unique<btBoxShape>(to_bt(Vector3d(size / 2))));
  world.add_static(shape, btTransform(btQuaternion::getIdentity(), to_bt(centre)), kObjectFriction);
}

// Needle wire (unscaled): arc radius 20 mm, wire radius 0.6 mm, 10 g.
constexpr double kArcRadius = 0.02 * S;
constexpr double kWireRadius = 0.0006 * S;
constexpr double kNeedleMass = 0.01;
constexpr int kNeedleSegments = 12;

}  // namespace

void add_table(BulletWorld& world) {
  // Table origin (0.5, 0, 0.001) real with its box 0.65 m above it.
  add_fixed_box(world, Vector3d(0.416, 0.538, 0.05) * S, Vector3d(0.5, 0, 0.001 + 0.65) * S);
}

double add_tray(BulletWorld& world, const Eigen::Vector3d& origin, bool with_pad) {
  add_fixed_box(world, Vector3d(0.120, 0.196, 0.000362) * S, origin + Vector3d(0, 0, 0.000181) * S);
  for (double side : {-1.0, 1.0}) {
    add_fixed_box(world, Vector3d(0.120, 0.003, 0.022) * S, origin + Vector3d(0, side * 0.095, 0.011) * S);
    add_fixed_box(world, Vector3d(0.003, 0.196, 0.022) * S, origin + Vector3d(side * 0.058, 0, 0.011) * S);
  }
  if (!with_pad) return origin.z() + 0.000362 * S;
  add_fixed_box(world, Vector3d(0.101, 0.170, 0.0052) * S, origin + Vector3d(0, 0, 0.0036) * S);
  return origin.z() + (0.0036 + 0.0026) * S;
}

Eigen::Isometry3d Needle::com_pose() const {
  return from_bt(body->getWorldTransform());
}

Eigen::Isometry3d Needle::waypoint_pose(int index) const {
  DSP_DEMAND(index >= 0 && index <= 5, "needle waypoint index " << index << " out of range 0..5");
  // (x, y, yaw) of the waypoint links in the base frame, unscaled (§11).
  static const double kWaypoints[6][3] = {{0, 0, 0},
                                          {-0.02, 0, 0},
                                          {-0.01414, -0.01414, 45},
                                          {-0.01414, 0.01414, -45},
                                          {-0.01, -0.01732, 60},
                                          {-0.01, 0.01732, -60}};
  Isometry3d local = Isometry3d::Identity();
  local.translation() = Vector3d(kWaypoints[index][0], kWaypoints[index][1], 0) * S;
  local.linear() = Eigen::AngleAxisd(kWaypoints[index][2] * psm::kDeg, Vector3d::UnitZ()).toRotationMatrix();
  return base_pose() * local;
}

Needle add_needle(BulletWorld& world, const Eigen::Isometry3d& base_pose) {
  // Centre of mass of a uniform semicircle of radius R: 2R/pi from the centre, toward the arc.
  const Vector3d com_in_base(-0.0127 * S, 0, 0);
  auto compound = std::make_unique<btCompoundShape>(false, kNeedleSegments);
  btCollisionShape* segment_shape = nullptr;
  const double span = psm::kPi / kNeedleSegments;
  const double chord = 2 * kArcRadius * std::sin(span / 2);
  segment_shape = world.own(std::make_unique<btCapsuleShapeX>(btScalar(kWireRadius), btScalar(chord)));
  for (int i = 0; i < kNeedleSegments; ++i) {
    // The arc covers base angles 90 deg .. 270 deg (the x <= 0 half).
    const double mid = psm::kPi / 2 + (i + 0.5) * span;
    const Vector3d centre = kArcRadius * std::cos(span / 2) * Vector3d(std::cos(mid), std::sin(mid), 0) - com_in_base;
    btTransform child(btQuaternion(btVector3(0, 0, 1), btScalar(mid + psm::kPi / 2)), to_bt(centre));
    compound->addChildShape(child, segment_shape);
  }
  btCollisionShape* shape = world.own(std::move(compound));
  Isometry3d com_offset = Isometry3d::Identity();
  com_offset.translation() = com_in_base;
  Needle needle;
  needle.base_in_com = com_offset.inverse();
  needle.body = world.add_dynamic(shape, kNeedleMass, to_bt(base_pose * com_offset), kObjectFriction);
  needle.body->setRollingFriction(0);
  return needle;
}

// The block (§11, unscaled): equilateral triangular prism (in-radius 0.005, corners at 0, 120,
// 240 deg rounded to radius 0.0097, height 0.0145) with a hexagonal through-hole (circum-radius
// 0.0048, vertices at +-30, +-90, +-150 deg). Six convex prisms, one per 60-degree sector between
// a hexagon edge and the outer boundary; corner sectors carry the rounded corner point.
btCollisionShape* make_peg_block_shape(BulletWorld& world) {
  constexpr double kHole = 0.0048;
  constexpr double kSide = 0.005 / 0.86602540378443864676;  // ray at 30 deg from a side normal
  constexpr double kCorner = 0.0097;
  constexpr double kHalfHeight = 0.0145 / 2;
  // Bullet's GJK/EPA misjudges penetrations of these thin (0.0042 world) walls that exceed the
  // shapes' margins, so each prism is its outline inset by kRound with margin kRound: a hull
  // rounded by kRound with the original outer size (the default 0.04 margin would swell it).
  constexpr double kRound = 0.0015;  // world units
  auto polar = [](double radius, double degrees) -> Eigen::Vector2d {
    return Eigen::Vector2d(radius * std::cos(degrees * psm::kDeg), radius * std::sin(degrees * psm::kDeg)) * psm::kScaling;
  };
  auto compound = std::make_unique<btCompoundShape>(false, 6);
  for (int k = 0; k < 6; ++k) {
    const double a = -30.0 + 60.0 * k;
    const double b = a + 60.0;
    // Counter-clockwise outline.
    std::vector<Eigen::Vector2d> outline = {polar(kHole, a), polar(kSide, a)};
    if (k % 2 == 0) outline.push_back(polar(kCorner, 60.0 * k));
    outline.push_back(polar(kSide, b));
    outline.push_back(polar(kHole, b));
    const size_t n = outline.size();
    auto hull = std::make_unique<btConvexHullShape>();
    for (size_t i = 0; i < n; ++i) {
      // Move the vertex so both adjacent edges shift inward by kRound.
      const Eigen::Vector2d prev = outline[(i + n - 1) % n], cur = outline[i], next = outline[(i + 1) % n];
      auto inward = [](const Eigen::Vector2d& from, const Eigen::Vector2d& to) -> Eigen::Vector2d {
        const Eigen::Vector2d d = (to - from).normalized();
        return Eigen::Vector2d(-d.y(), d.x());  // left normal of a counter-clockwise edge
      };
      const Eigen::Vector2d n1 = inward(prev, cur), n2 = inward(cur, next);
      const Eigen::Vector2d p = cur + kRound * (n1 + n2) / (1.0 + n1.dot(n2));
      for (double z : {-kHalfHeight * psm::kScaling + kRound, kHalfHeight * psm::kScaling - kRound}) {
        hull->addPoint(btVector3(btScalar(p.x()), btScalar(p.y()), btScalar(z)), false);
      }
    }
    hull->recalcLocalAabb();
    hull->setMargin(btScalar(kRound));
    compound->addChildShape(btTransform::getIdentity(), world.own(std::move(hull)));
  }
  return world.own(std::move(compound));
}


}  // namespace dspbench::scene
