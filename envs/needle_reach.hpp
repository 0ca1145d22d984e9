// NeedleReach-v0 (SurRoL): move the closed tool tip 2.5 cm (world) above the apex of a needle
// lying on a tray pad. Single PSM1, yaw mode with rotation and jaw forced off.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "envs/env.hpp"
#include "envs/bullet_world.hpp"
#include "envs/psm_arm.hpp"
#include "envs/psm_scene.hpp"

namespace dspbench {

class NeedleReachEnv : public Env {
 public:
  static constexpr int kSubstepsPerStep = 48;   // 0.2 s per env step at 1/240 s
  static constexpr int kSettleSubsteps = 60;    // 0.25 s before the goal is read
  static constexpr double kSuccessDistance = 0.025;

  NeedleReachEnv();
  ~NeedleReachEnv() override;

  static const TaskSpec& task_spec();
  const TaskSpec& spec() const override { return task_spec(); }
  StepResult reset(uint64_t seed) override;
  StepResult step(const VecD& action) override;
  std::unique_ptr<Expert> make_expert(int perturbation, Rng& rng) override;
  std::vector<double> state_vector() const override;

  // Privileged, read-only views for experts and tests.
  Eigen::Vector3d tip_position() const;
  Eigen::Vector3d goal() const { return goal_; }
  Eigen::Vector3d needle_com_position() const;
  // Needle waypoint link 1: the apex of the arc.
  Eigen::Vector3d needle_apex_position() const;
  // World z of the pad surface the needle rests on.
  static double pad_top_z();
  const PsmArm& arm() const;
  const btRigidBody* needle_body() const { return needle_.body; }

 private:
  void build_scene(uint64_t seed);
  void simulate(int substeps);
  bool state_is_finite() const;
  StepResult observe(bool finite) const;

  std::unique_ptr<BulletWorld> world_;
  std::unique_ptr<PsmArm> arm_;
  scene::Needle needle_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
};

}  // namespace dspbench
