// The four SurRoL ECM camera tasks (§10A-§10E): ECMReach, MisOrient, StaticTrack, ActiveTrack.
//
// The ECM itself is kinematic and has no collision bodies (it never reaches the cubes, which
// lie 0.6 m below its camera): its joints follow SurRoL's position-motor law, removing 10 % of
// the error to the target every 1/240 s substep. The cubes are Bullet rigid bodies.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "envs/bullet_world.hpp"
#include "envs/ecm_kinematics.hpp"
#include "envs/env.hpp"

namespace dspbench {

class EcmEnv : public Env {
 public:
  static constexpr int kSubstepsPerStep = 24;  // 0.1 s per env step
  static constexpr int kSettleSubsteps = 60;
  static constexpr double kMotorGain = 0.1;

  ~EcmEnv() override;

  StepResult reset(uint64_t seed) override;
  StepResult step(const VecD& action) override;
  std::vector<double> state_vector() const override;

  // Privileged, read-only views for experts and tests.
  const ecm::Joints& joints() const { return q_; }
  const ecm::Joints& joint_targets() const { return q_target_; }
  Eigen::Isometry3d end_world() const;
  Eigen::Isometry3d tip_world() const;
  Eigen::Vector3d end_position_rcm() const { return ecm::dh_forward(q_, 4).translation(); }
  ecm::Camera camera() const { return ecm::Camera::from_links(end_world(), tip_world()); }
  const std::vector<btRigidBody*>& cubes() const { return cubes_; }  // [0] is the target
  double cube_half_extent() const { return cube_half_; }

  // Image of the target cube: centroid of its visible part in normalised image coordinates.
  struct TargetImage {
    bool in_view = false;       // some unoccluded part of the cube lies inside the image
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    int visible_samples = 0;
  };
  TargetImage target_image() const;
  // Roll rate written by the last cVc command (observation entry and achieved goal).
  double wz() const { return wz_; }
  // The tracking oracles store their pixel error; cVc damps the roll correction with it.
  void set_pixel_error(const Eigen::Vector2d& h) { pixel_error_ = h; }

 protected:
  EcmEnv() = default;
  const char* task_name() const { return spec().name.c_str(); }

  // Loads the task's objects and sets the initial joints.
  virtual void setup_scene(Rng& rng) = 0;
  virtual void sample_goal(Rng& /*rng*/) {}
  // Clipped, finite action -> joint targets.
  virtual void apply_action(const double* action) = 0;
  virtual void simulate_step() { simulate(kSubstepsPerStep); }
  virtual StepResult observe(bool finite) const = 0;
  virtual void append_task_state(std::vector<double>& /*out*/) const {}
  // After the physics of a step (and the image refresh), before observe().
  virtual void after_step() {}
  // Called before the world is dropped (remove constraints the task owns).
  virtual void release_world() {}

  void simulate(int substeps);
  void substep();
  void reset_joints(const ecm::Joints& q);
  // Action modes (§10A.3); each drops the command when the new targets leave the limits.
  void command_dmove(const Eigen::Vector3d& action);
  void command_droll(double action);
  void command_cvc(const Eigen::Vector3d& action);
  // Rejection sampling of cube centres at least `min_distance` apart (§10D). The first
  // `fixed.size()` centres are given; `count` more are drawn in the box.
  std::vector<Eigen::Vector2d> sample_cube_centres(Rng& rng, std::vector<Eigen::Vector2d> fixed, int count,
                                                   double x_lo, double x_hi, double y_lo, double y_hi,
                                                   double min_distance) const;
  btRigidBody* add_cube(const Eigen::Vector3d& centre, double yaw, double half_extent);
  void write_robot_state(double* out6) const;
  // Tracking observation (§10D): robot state, in_view, centroid, wz.
  void write_tracking_observation(double* out10) const;
  bool state_is_finite() const;

  std::unique_ptr<BulletWorld> world_;
  ecm::Joints q_{};
  ecm::Joints q_target_{};
  std::vector<btRigidBody*> cubes_;
  double cube_half_ = 0.05;
  double wz_ = 0.0;
  Eigen::Vector2d pixel_error_ = Eigen::Vector2d::Zero();
  Eigen::Matrix3d reference_tip_rotation_ = Eigen::Matrix3d::Identity();  // R_c0 of cVc
  TargetImage image_;  // target_image() of the current state, refreshed by reset/step

 public:
  // The cached image of the current state (tracking tasks).
  const TargetImage& current_image() const { return image_; }
};

class EcmReachEnv : public EcmEnv {
 public:
  static constexpr double kSuccessDistance = 0.005;
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  const Eigen::Vector3d& goal() const { return goal_; }

 protected:
  void setup_scene(Rng& rng) override;
  void sample_goal(Rng& rng) override;
  void apply_action(const double* action) override;
  StepResult observe(bool finite) const override;
  void append_task_state(std::vector<double>& out) const override;

 private:
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
};

class MisOrientEnv : public EcmEnv {
 public:
  static constexpr double kSuccessAngle = 0.01;
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  double misorientation() const;

 protected:
  void setup_scene(Rng& rng) override;
  void apply_action(const double* action) override;
  StepResult observe(bool finite) const override;
};

class StaticTrackEnv : public EcmEnv {
 public:
  static constexpr double kSuccessRadius = 0.01;
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;

 protected:
  void setup_scene(Rng& rng) override;
  void apply_action(const double* action) override;
  StepResult observe(bool finite) const override;
};

class ActiveTrackEnv : public EcmEnv {
 public:
  static constexpr int kTrajectorySamples = 2000;
  static constexpr int kSamplesPerStep = 10;
  // Our success rule (SurRoL defines none): the target's centroid stayed within kSuccessRadius
  // of the image centre, and in view, over each of the last kSuccessWindow env steps.
  static constexpr double kSuccessRadius = 0.2;
  static constexpr int kSuccessWindow = 50;
  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  const std::vector<Eigen::Vector2d>& trajectory() const { return trajectory_; }
  int trajectory_index() const { return index_; }
  // SurRoL's early-stop condition (our Env interface has no `done`; the runner may read it).
  bool target_lost() const;

 protected:
  void setup_scene(Rng& rng) override;
  void apply_action(const double* action) override;
  void simulate_step() override;
  StepResult observe(bool finite) const override;
  void append_task_state(std::vector<double>& out) const override;
  void after_step() override;
  void release_world() override;

 public:
  ~ActiveTrackEnv() override;

 private:
  std::vector<Eigen::Vector2d> trajectory_;
  int index_ = 0;
  btPoint2PointConstraint* pin_ = nullptr;
  std::unique_ptr<btPoint2PointConstraint> pin_owner_;
  int steps_in_radius_ = 0;
  bool lost_ = false;
};

// Periodic interpolating cubic spline (C2, chord-length parameter normalised to [0, 1]) through
// `points` (the first point is not repeated), sampled at `samples` evenly spaced parameters in
// [0, 1] inclusive: scipy's splprep(s=0, per=True) + splev(linspace(0, 1, samples)).
std::vector<Eigen::Vector2d> periodic_spline(const std::vector<Eigen::Vector2d>& points, int samples);

}  // namespace dspbench
