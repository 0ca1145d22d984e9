#include "envs/needle_reach.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "tests/envs/digest.hpp"

namespace dspbench {
namespace {

using test_support::Digest;

struct Episode {
  bool final_success = false;
  bool any_success = false;
  bool all_finite = true;
  bool deviated = false;
  uint64_t digest = 0;
};

Episode run_episode(NeedleReachEnv& env, uint64_t seed, int perturbation = 0) {
  Episode out;
  Digest digest;
  StepResult r = env.reset(seed);
  digest.add(r.observation);
  digest.add(env.state_vector());
  Rng rng(seed + 1000);
  auto expert = env.make_expert(perturbation, rng);
  for (int t = 0; t < env.spec().horizon; ++t) {
    r = env.step(expert->act());
    digest.add(r.observation);
    digest.add(r.desired_goal);
    digest.add(env.state_vector());
    out.any_success = out.any_success || r.success;
    out.all_finite = out.all_finite && r.finite;
  }
  out.final_success = r.success;
  out.deviated = expert->deviating();
  out.digest = digest.h;
  return out;
}

TEST(NeedleReach, SpecMatchesSurRoL) {
  const TaskSpec& s = NeedleReachEnv::task_spec();
  EXPECT_EQ(s.name, "NeedleReach");
  EXPECT_EQ(s.arm, "PSM");
  EXPECT_EQ(s.obs_dim, 7);
  EXPECT_EQ(s.goal_dim, 3);
  EXPECT_EQ(s.act_dim, 5);
  EXPECT_EQ(s.horizon, 50);
  ASSERT_EQ(s.perturbations.size(), 2u);
  EXPECT_EQ(s.perturbations[0].name, "didnt_reach");
  EXPECT_EQ(s.perturbations[1].name, "bad_reach");
}

TEST(NeedleReach, InitialArmPoseMatchesSpec) {
  NeedleReachEnv env;
  const StepResult r = env.reset(1);
  ASSERT_EQ(r.observation.size(), 7);
  EXPECT_NEAR(r.observation[0], 2.5, 1e-9);
  EXPECT_NEAR(r.observation[1], 0.25, 1e-9);
  EXPECT_NEAR(r.observation[2], 3.776, 1e-9);
  EXPECT_NEAR(r.observation[3], -psm::kPi / 2, 1e-9);
  EXPECT_NEAR(r.observation[4], 0.0, 1e-9);
  EXPECT_NEAR(r.observation[5], psm::kPi / 2, 1e-9);
  EXPECT_NEAR(r.observation[6], 0.0, 1e-12);
  EXPECT_LT((env.tip_position() - Eigen::Vector3d(2.5, 0.25, 3.725)).norm(), 1e-9);
  const psm::Joints expected = {0.2505, -0.0078, 0.1068, -0.3388, -0.0776, -0.2386};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(env.arm().joints()[i], expected[i], 1e-4) << "joint " << i;
}

TEST(NeedleReach, NeedleSettlesOnPad) {
  NeedleReachEnv env;
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    env.reset(seed);
    const Eigen::Vector3d apex = env.needle_apex_position();
    // The wire (radius 0.003 world) rests on the pad: its centre line 0.003 above the pad top.
    EXPECT_NEAR(apex.z(), NeedleReachEnv::pad_top_z() + 0.003, 0.002) << "seed " << seed;
    EXPECT_NEAR(env.needle_com_position().z(), NeedleReachEnv::pad_top_z() + 0.003, 0.002) << "seed " << seed;
    EXPECT_NEAR(env.goal().z(), apex.z() + 0.025, 1e-12);
    // It fell straight down: still inside the spawn box around the tray centre.
    EXPECT_NEAR(env.needle_com_position().x(), 2.75, 0.12);
    EXPECT_NEAR(env.needle_com_position().y(), 0.0, 0.12);
  }
}

TEST(NeedleReach, CleanExpertSucceeds) {
  NeedleReachEnv env;
  int final_successes = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Episode e = run_episode(env, seed);
    EXPECT_TRUE(e.all_finite) << "seed " << seed;
    EXPECT_FALSE(e.deviated) << "seed " << seed;
    final_successes += e.final_success;
  }
  EXPECT_GE(final_successes, 98);
}

TEST(NeedleReach, SameSeedIsBitIdenticalAndSeedsDiffer) {
  NeedleReachEnv env;
  const uint64_t a = run_episode(env, 42).digest;
  NeedleReachEnv other;
  run_episode(other, 7);  // history in another env or the same one must not matter
  const uint64_t b = run_episode(other, 42).digest;
  EXPECT_EQ(a, b);
  EXPECT_EQ(run_episode(env, 42).digest, a);
  EXPECT_NE(run_episode(env, 43).digest, a);
}

TEST(NeedleReach, ActionsAreClipped) {
  NeedleReachEnv a;
  NeedleReachEnv b;
  a.reset(5);
  b.reset(5);
  VecD big(5);
  big << 7.0, -3.0, -40.0, 9.0, 5.0;
  VecD unit(5);
  unit << 1.0, -1.0, -1.0, 0.0, -1.0;  // rotation and jaw are forced anyway
  const StepResult ra = a.step(big);
  const StepResult rb = b.step(unit);
  EXPECT_EQ(ra.observation, rb.observation);
  EXPECT_EQ(a.state_vector(), b.state_vector());
  // One full-scale step moves the EEF by about 0.05 world per axis (99.4 % of it within 48 substeps).
  EXPECT_NEAR(ra.observation[0], 2.5 + 0.05, 0.002);
  EXPECT_NEAR(ra.observation[2], 3.776 - 0.05, 0.002);
  EXPECT_NEAR(ra.observation[6], 0.0, 1e-12);  // jaw stays closed
}

TEST(NeedleReach, RejectsBadCalls) {
  NeedleReachEnv env;
  EXPECT_THROW(env.step(VecD::Zero(5)), Error);
  env.reset(0);
  EXPECT_THROW(env.step(VecD::Zero(4)), Error);
  Rng rng(1);
  try {
    env.make_expert(3, rng);
    FAIL() << "perturbation 3 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("didnt_reach"), std::string::npos) << e.what();
  }
  VecD nan = VecD::Zero(5);
  nan[0] = std::nan("");
  EXPECT_FALSE(env.step(nan).finite);
}

TEST(NeedleReach, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  NeedleReachEnv env;
  int reach_failures = 0;
  int bad_reach_successes = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Episode miss = run_episode(env, seed, 1);
    EXPECT_TRUE(miss.deviated);
    reach_failures += !miss.final_success;
    const Episode detour = run_episode(env, seed, 2);
    EXPECT_TRUE(detour.deviated);
    bad_reach_successes += detour.final_success;
  }
  EXPECT_EQ(reach_failures, 10);
  EXPECT_GE(bad_reach_successes, 9);
}

// The kinematic jaws push the dynamic needle: pressing the closed tip down onto the apex
// makes a jaw contact and shoves the needle aside.
TEST(NeedleReach, JawsContactTheNeedle) {
  NeedleReachEnv env;
  env.reset(9);
  const Eigen::Vector3d start = env.needle_com_position();
  Eigen::Vector3d target = env.needle_apex_position() - Eigen::Vector3d(0, 0, 0.01);
  bool touched = false;
  for (int t = 0; t < 10 && !touched; ++t) {
    Eigen::Vector3d d = (target - env.tip_position()) / 0.05;
    VecD action = VecD::Zero(5);
    action.head<3>() = d.cwiseMax(-1.0).cwiseMin(1.0);
    env.step(action);
    touched = env.arm().link_touches(PsmArm::kJaw1, env.needle_body()) ||
              env.arm().link_touches(PsmArm::kJaw2, env.needle_body());
  }
  EXPECT_TRUE(touched);
  EXPECT_GT((env.needle_com_position() - start).norm(), 1e-4);
}

// Not an assertion on speed (machines differ), only a report in the log.
TEST(NeedleReach, ReportsStepRate) {
  NeedleReachEnv env;
  env.reset(3);
  Rng rng(3);
  auto expert = env.make_expert(0, rng);
  const int steps = 500;
  const auto start = std::chrono::steady_clock::now();
  for (int t = 0; t < steps; ++t) {
    if (t % 50 == 0) {
      env.reset(static_cast<uint64_t>(t));
      expert = env.make_expert(0, rng);
    }
    env.step(expert->act());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ NeedleReach ] %.1f env steps/s, %.3f ms/step (incl. resets)\n", steps / seconds, 1e3 * seconds / steps);
}

}  // namespace
}  // namespace dspbench
