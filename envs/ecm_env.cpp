#include "envs/ecm_env.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/psm_kinematics.hpp"

namespace dspbench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kCubeMass = 0.1;
constexpr double kCubeFriction = 0.5;  // cubes declare none: Bullet's default
constexpr double kPlaneFriction = 1.0;
constexpr int kMaxPlacementTries = 10000;
constexpr int kFaceGrid = 6;  // visibility samples per face edge (36 per visible face)
constexpr double kNear = 0.01;

}  // namespace

EcmEnv::~EcmEnv() { world_.reset(); }

Eigen::Isometry3d EcmEnv::end_world() const { return ecm::rcm_world_pose() * ecm::dh_forward(q_, 4); }
Eigen::Isometry3d EcmEnv::tip_world() const { return end_world() * ecm::end_T_tip(); }

StepResult EcmEnv::reset(uint64_t seed) {
  if (world_) release_world();
  cubes_.clear();
  world_ = std::make_unique<BulletWorld>();
  btCollisionShape* plane = world_->own(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), btScalar(0)));
  btTransform plane_pose = btTransform::getIdentity();
  plane_pose.setOrigin(btVector3(0, 0, btScalar(-0.001)));
  world_->add_static(plane, plane_pose, kPlaneFriction);

  wz_ = 0.0;
  pixel_error_.setZero();
  reference_tip_rotation_ = (ecm::rcm_world_pose() * ecm::dh_forward(ecm::Joints{}, 4) * ecm::end_T_tip()).linear();
  Rng rng = Rng(seed).child(std::string(task_name()) + "/scene");
  setup_scene(rng);
  simulate(kSettleSubsteps);
  sample_goal(rng);
  image_ = cubes_.empty() ? TargetImage{} : target_image();
  after_step();
  return observe(state_is_finite());
}

StepResult EcmEnv::step(const VecD& action) {
  DSP_DEMAND(world_ != nullptr, task_name() << ": step() called before reset()");
  const int n = spec().act_dim;
  DSP_DEMAND(action.size() == n, task_name() << " expects an action of size " << n << ", got " << action.size());
  double a[3] = {0, 0, 0};
  if (!clipped_action(action, a)) return observe(false);
  apply_action(a);
  simulate_step();
  const bool finite = state_is_finite();
  if (finite && !cubes_.empty()) image_ = target_image();
  after_step();
  return observe(finite);
}

void EcmEnv::simulate(int substeps) {
  for (int i = 0; i < substeps; ++i) substep();
}

void EcmEnv::substep() {
  for (int i = 0; i < 4; ++i) q_[i] += kMotorGain * (q_target_[i] - q_[i]);
  world_->step();
}

void EcmEnv::reset_joints(const ecm::Joints& q) {
  q_ = q;
  q_target_ = q;
}

void EcmEnv::command_dmove(const Eigen::Vector3d& action) {
  const ecm::Joints q = ecm::position_ik(end_position_rcm() + 0.01 * action, q_[3]);
  if (ecm::within_limits(q)) q_target_ = q;
}

void EcmEnv::command_droll(double action) {
  ecm::Joints q = q_;
  q[3] += action * 3.0 * ecm::kDeg;
  if (ecm::within_limits(q)) q_target_ = q;
}

void EcmEnv::command_cvc(const Eigen::Vector3d& action) {
  const double dz = ecm::roll_error(reference_tip_rotation_, tip_world().linear());
  wz_ = 25.0 * dz * std::exp(-0.1 * pixel_error_.norm());
  const Eigen::Vector4d dq = ecm::cvc_joint_rates(q_, 0.01 * action, wz_);
  ecm::Joints q = q_;
  for (int i = 0; i < 4; ++i) q[i] += 0.05 * dq[i];
  if (ecm::within_limits(q)) q_target_ = q;
}

std::vector<Eigen::Vector2d> EcmEnv::sample_cube_centres(Rng& rng, std::vector<Eigen::Vector2d> centres, int count,
                                                        double x_lo, double x_hi, double y_lo, double y_hi,
                                                        double min_distance) const {
  // SurRoL gives up after 100 tries and leaves the cube at the origin, where it may overlap
  // another; we keep drawing so that no two cubes ever overlap.
  for (int k = 0; k < count; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < kMaxPlacementTries && !placed; ++attempt) {
      const Vector2d c(rng.uniform(x_lo, x_hi), rng.uniform(y_lo, y_hi));
      placed = true;
      for (const Vector2d& other : centres) {
        if ((other - c).norm() < min_distance) {
          placed = false;
          break;
        }
      }
      if (placed) centres.push_back(c);
    }
    DSP_DEMAND(placed, task_name() << ": could not place cube " << k << " after " << kMaxPlacementTries << " tries");
  }
  return centres;
}

btRigidBody* EcmEnv::add_cube(const Eigen::Vector3d& centre, double yaw, double half_extent) {
  btCollisionShape* shape = world_->own(std::make_unique<btBoxShape>(
      btVector3(btScalar(half_extent), btScalar(half_extent), btScalar(half_extent))));
  Isometry3d pose = Isometry3d::Identity();
  pose.translation() = centre;
  pose.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  btRigidBody* body = world_->add_dynamic(shape, kCubeMass, to_bt(pose), kCubeFriction);
  cubes_.push_back(body);
  cube_half_ = half_extent;
  return body;
}

EcmEnv::TargetImage EcmEnv::target_image() const {
  DSP_DEMAND(!cubes_.empty(), task_name() << ": no target cube");
  const btRigidBody* target = cubes_.front();
  const ecm::Camera cam = camera();
  const Isometry3d pose = from_bt(target->getWorldTransform());
  const double h = cube_half_;
  TargetImage out;
  Vector2d sum = Vector2d::Zero();
  double weight_sum = 0.0;
  const btCollisionWorld& world = world_->world();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      const Vector3d normal = sign * pose.linear().col(axis);
      const Vector3d face_centre = pose.translation() + h * normal;
      if (normal.dot(cam.eye - face_centre) <= 0) continue;  // back face
      const Vector3d t1 = pose.linear().col((axis + 1) % 3);
      const Vector3d t2 = pose.linear().col((axis + 2) % 3);
      for (int i = 0; i < kFaceGrid; ++i) {
        for (int j = 0; j < kFaceGrid; ++j) {
          const double a = (2.0 * i + 1.0) / kFaceGrid - 1.0;
          const double b = (2.0 * j + 1.0) / kFaceGrid - 1.0;
          const Vector3d p = face_centre + h * (a * t1 + b * t2);
          double depth = 0.0;
          const Vector2d c = cam.project(p, &depth);
          if (depth <= kNear || std::abs(c.x()) > 1.0 || std::abs(c.y()) > 1.0) continue;  // outside the image
          // Occlusion: the first body hit by the ray from the eye (extended 1 mm past the
          // sample) must be the target itself.
          const Vector3d ray = p - cam.eye;
          const btVector3 from = to_bt(cam.eye);
          const btVector3 to = to_bt(Vector3d(p + 1e-3 * ray.normalized()));
          btCollisionWorld::ClosestRayResultCallback hit(from, to);
          world.rayTest(from, to, hit);
          if (!hit.hasHit() || hit.m_collisionObject != target) continue;
          // Image-plane area of the sample's surface patch: |n·r| / depth^3 (constant factors drop).
          const double w = std::abs(normal.dot(ray)) / (depth * depth * depth);
          sum += w * c;
          weight_sum += w;
          ++out.visible_samples;
        }
      }
    }
  }
  if (out.visible_samples > 0 && weight_sum > 0) {
    out.in_view = true;
    out.centroid = sum / weight_sum;
  } else {
    // SurRoL's fallback when no target pixel is visible: project the centre of mass.
    out.centroid = cam.project(pose.translation());
  }
  return out;
}

void EcmEnv::write_robot_state(double* out6) const {
  const Isometry3d end = ecm::dh_forward(q_, 4);
  const Vector3d e = psm::euler_xyz(end.linear() * ecm::end_T_tip().linear());
  for (int i = 0; i < 3; ++i) {
    out6[i] = end.translation()[i];
    out6[3 + i] = e[i];
  }
}

void EcmEnv::write_tracking_observation(double* out10) const {
  write_robot_state(out10);
  out10[6] = image_.in_view ? 1.0 : 0.0;
  out10[7] = image_.centroid.x();
  out10[8] = image_.centroid.y();
  out10[9] = wz_;
}

bool EcmEnv::state_is_finite() const {
  for (double v : q_) {
    if (!std::isfinite(v)) return false;
  }
  for (double v : q_target_) {
    if (!std::isfinite(v)) return false;
  }
  if (!std::isfinite(wz_)) return false;
  for (const btRigidBody* body : cubes_) {
    const btTransform& t = body->getWorldTransform();
    const btQuaternion q = t.getRotation();
    for (const btVector3& v : {t.getOrigin(), body->getLinearVelocity(), body->getAngularVelocity()}) {
      if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z())) return false;
    }
    if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()) || !std::isfinite(q.w())) return false;
  }
  return true;
}

std::vector<double> EcmEnv::state_vector() const {
  DSP_DEMAND(world_ != nullptr, task_name() << ": state_vector() called before reset()");
  std::vector<double> out;
  out.reserve(16 + 13 * cubes_.size());
  out.insert(out.end(), q_.begin(), q_.end());
  out.insert(out.end(), q_target_.begin(), q_target_.end());
  out.insert(out.end(), {wz_, pixel_error_.x(), pixel_error_.y()});
  for (const btRigidBody* body : cubes_) {
    const btTransform& t = body->getWorldTransform();
    const btQuaternion q = t.getRotation();
    for (const btVector3& v : {t.getOrigin(), body->getLinearVelocity(), body->getAngularVelocity()}) {
      out.insert(out.end(), {double(v.x()), double(v.y()), double(v.z())});
    }
    out.insert(out.end(), {double(q.x()), double(q.y()), double(q.z()), double(q.w())});
  }
  append_task_state(out);
  return out;
}

}  // namespace dspbench
