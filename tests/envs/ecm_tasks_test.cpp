#include "envs/ecm_env.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "tests/envs/digest.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Vector3d;

using test_support::Digest;

struct Episode {
  bool final_success = false;
  bool any_success = false;
  bool all_finite = true;
  double reward = 0.0;
  uint64_t digest = 0;
};

Episode run_episode(Env& env, uint64_t seed, int max_steps = 1 << 30) {
  Episode out;
  Digest digest;
  StepResult r = env.reset(seed);
  digest.add(r.observation);
  digest.add(env.state_vector());
  Rng rng(seed + 1000);
  auto expert = env.make_expert(0, rng);
  for (int t = 0; t < std::min(env.spec().horizon, max_steps); ++t) {
    r = env.step(expert->act());
    EXPECT_EQ(r.observation.size(), env.spec().obs_dim);
    EXPECT_EQ(r.desired_goal.size(), env.spec().goal_dim);
    digest.add(r.observation);
    digest.add(r.desired_goal);
    digest.add(env.state_vector());
    out.any_success = out.any_success || r.success;
    out.all_finite = out.all_finite && r.finite;
    out.reward += r.reward;
  }
  out.final_success = r.success;
  out.digest = digest.h;
  return out;
}

// Success rate of the clean expert over seeds [0, episodes); prints it for the log.
double expert_rate(Env& env, int episodes, double* mean_return = nullptr) {
  int successes = 0;
  double total = 0.0;
  for (int seed = 0; seed < episodes; ++seed) {
    const Episode e = run_episode(env, static_cast<uint64_t>(seed));
    EXPECT_TRUE(e.all_finite) << env.spec().name << " seed " << seed;
    successes += e.final_success;
    total += e.reward;
  }
  const double rate = static_cast<double>(successes) / episodes;
  std::printf("[ %s ] clean expert: %d/%d final successes, mean return %.3f\n", env.spec().name.c_str(), successes,
              episodes, total / episodes);
  if (mean_return) *mean_return = total / episodes;
  return rate;
}

TEST(EcmKinematics, RcmAndOpticalAxisMatchSpec) {
  const Eigen::Isometry3d rcm = ecm::rcm_world_pose();
  EXPECT_LT((rcm.translation() - Vector3d(0.5313, 0, 0.7841)).norm(), 2e-4);
  EXPECT_LT((rcm.linear().col(0) - Vector3d(0, -1, 0)).norm(), 1e-9);
  EXPECT_LT((rcm.linear().col(2) - Vector3d(0.5, 0, std::sqrt(0.75))).norm(), 1e-9);
  const Eigen::Isometry3d end = rcm * ecm::dh_forward({0, 0, 0.04, 0});
  EXPECT_LT((end.translation() - Vector3d(0.511, 0, 0.749)).norm(), 1e-3);
  EXPECT_LT((end.linear().col(2) - Vector3d(-0.5, 0, -std::sqrt(0.75))).norm(), 1e-9);
}

TEST(EcmKinematics, PositionIkRoundTripAndLimits) {
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    ecm::Joints q;
    for (int i = 0; i < 3; ++i) q[i] = rng.uniform(ecm::kLowerLimits[i], ecm::kUpperLimits[i]);
    q[2] = rng.uniform(0.0, ecm::kUpperLimits[2]);  // q3 < -0.0007 puts the eye behind the RCM
    q[3] = rng.uniform(-1.5, 1.5);
    ASSERT_TRUE(ecm::within_limits(q));
    const ecm::Joints back = ecm::position_ik(ecm::dh_forward(q).translation(), q[3]);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], q[i], 1e-9) << "joint " << i;
  }
  // ECMReach's start (§10B).
  const ecm::Joints q0 = ecm::position_ik(ecm::rcm_world_pose().inverse() * Vector3d(0.5, 0, 0.70), 0);
  EXPECT_NEAR(q0[0], 0.0, 1e-6);
  EXPECT_NEAR(q0[1], -0.16698, 1e-4);
  EXPECT_NEAR(q0[2], 0.08903, 1e-4);
  EXPECT_FALSE(ecm::within_limits({0, 0, 0.3, 0}));
  EXPECT_FALSE(ecm::within_limits({0, 70 * ecm::kDeg, 0.1, 0}));
  EXPECT_FALSE(ecm::within_limits({-91 * ecm::kDeg, 0, 0.1, 0}));
  EXPECT_TRUE(ecm::within_limits({0, 0, 0.1, 10.0}));  // roll is unlimited in SurRoL
}

TEST(EcmKinematics, JacobianMatchesFiniteDifferences) {
  const ecm::Joints q = {0.2, -0.3, 0.1, 0.4};
  const auto j = ecm::jacobian(q);
  const double eps = 1e-6;
  for (int i = 0; i < 4; ++i) {
    ecm::Joints a = q, b = q;
    a[i] += eps;
    b[i] -= eps;
    const Vector3d dv = (ecm::dh_forward(a).translation() - ecm::dh_forward(b).translation()) / (2 * eps);
    EXPECT_LT((dv - j.block<3, 1>(0, i)).norm(), 1e-6) << "joint " << i;
  }
}

TEST(EcmKinematics, OpticalAxisPointProjectsToImageCentre) {
  const ecm::Joints q = {0.3, 0.2, 0.1, 0.5};
  const Eigen::Isometry3d end = ecm::rcm_world_pose() * ecm::dh_forward(q);
  const ecm::Camera cam = ecm::Camera::from_links(end, end * ecm::end_T_tip());
  double depth = 0;
  const Eigen::Vector2d c = cam.project(cam.eye + 0.7 * cam.forward, &depth);
  EXPECT_NEAR(c.norm(), 0.0, 1e-12);
  EXPECT_NEAR(depth, 0.7, 1e-12);
  // A point at the upper-right image corner direction.
  const Eigen::Vector2d corner =
      cam.project(cam.eye + cam.forward + ecm::kTanHalfFov * (cam.right + cam.up));
  EXPECT_NEAR(corner.x(), 1.0, 1e-12);
  EXPECT_NEAR(corner.y(), -1.0, 1e-12);
}

TEST(EcmKinematics, MisorientationIsZeroAtReferenceAndTracksRoll) {
  const Eigen::Isometry3d t0 = ecm::rcm_world_pose() * ecm::dh_forward({0, 0, 0, 0}) * ecm::end_T_tip();
  EXPECT_NEAR(ecm::misorientation(t0, t0), 0.0, 1e-12);
  const Eigen::Isometry3d rolled = ecm::rcm_world_pose() * ecm::dh_forward({0, 0, 0, 0.2}) * ecm::end_T_tip();
  EXPECT_NEAR(std::abs(ecm::misorientation(rolled, t0)), 0.2, 1e-6);
}

TEST(EcmKinematics, PeriodicSplineInterpolatesAndCloses) {
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {1.2, 1}, {0.3, 1.4}, {-0.5, 0.6}};
  const auto s = periodic_spline(pts, 2001);
  EXPECT_LT((s.front() - pts[0]).norm(), 1e-12);
  EXPECT_LT((s.back() - pts[0]).norm(), 1e-9);
  for (size_t k = 1; k < s.size(); ++k) EXPECT_LT((s[k] - s[k - 1]).norm(), 0.01);
}

TEST(EcmTasks, SpecsMatchSurRoL) {
  struct Want {
    std::unique_ptr<Env> env;
    int obs, goal, act, horizon;
  };
  std::vector<Want> wants;
  wants.push_back({make_ecm_reach(), 6, 3, 3, 50});
  wants.push_back({make_mis_orient(), 9, 1, 1, 50});
  wants.push_back({make_static_track(), 10, 3, 3, 50});
  wants.push_back({make_active_track(), 10, 0, 3, 500});
  for (const Want& w : wants) {
    const TaskSpec& s = w.env->spec();
    EXPECT_EQ(s.arm, "ECM");
    EXPECT_EQ(s.obs_dim, w.obs) << s.name;
    EXPECT_EQ(s.goal_dim, w.goal) << s.name;
    EXPECT_EQ(s.act_dim, w.act) << s.name;
    EXPECT_EQ(s.horizon, w.horizon) << s.name;
    EXPECT_TRUE(s.perturbations.empty()) << s.name;
    EXPECT_FALSE(s.description.empty());
  }
}

TEST(EcmTasks, Registered) {
  for (const char* name : {"ECMReach", "MisOrient", "StaticTrack", "ActiveTrack"}) {
    auto env = make_env(name);
    EXPECT_EQ(env->spec().name, name);
    EXPECT_EQ(task_spec(name).arm, "ECM");
  }
}

TEST(EcmTasks, CubesDoNotOverlap) {
  StaticTrackEnv st;
  ActiveTrackEnv at;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    for (EcmEnv* env : {static_cast<EcmEnv*>(&st), static_cast<EcmEnv*>(&at)}) {
      env->reset(seed);
      const auto& cubes = env->cubes();
      ASSERT_EQ(cubes.size(), 19u);
      const double min_distance = env == &st ? 0.15 : 0.12;
      for (size_t i = 0; i < cubes.size(); ++i) {
        for (size_t j = i + 1; j < cubes.size(); ++j) {
          btVector3 d = cubes[i]->getWorldTransform().getOrigin() - cubes[j]->getWorldTransform().getOrigin();
          d.setZ(0);
          // Rejection sampling keeps centres apart by more than a cube diagonal; settling
          // moves them by far less than the slack.
          EXPECT_GT(d.length(), min_distance - 1e-3) << env->spec().name << " seed " << seed << " cubes " << i << "," << j;
          EXPECT_GT(d.length(), 2 * std::sqrt(2.0) * env->cube_half_extent());
        }
      }
    }
  }
}

// Test access to the world, to move cubes by hand.
class StaticTrackProbe : public StaticTrackEnv {
 public:
  void move(btRigidBody* body, const Vector3d& centre) {
    btTransform pose = body->getWorldTransform();
    pose.setOrigin(to_bt(centre));
    body->setWorldTransform(pose);
    world_->world().updateSingleAabb(body);
  }
};

TEST(EcmTasks, TargetOnOpticalAxisIsCentredAndOcclusionHidesIt) {
  StaticTrackProbe env;
  env.reset(0);
  const ecm::Camera cam = env.camera();
  // Put the target where the optical axis meets z = 0.05, and check it is seen at the centre.
  const double t = (0.05 - cam.eye.z()) / cam.forward.z();
  const Vector3d on_axis = cam.eye + t * cam.forward;
  btRigidBody* target = env.cubes()[0];
  btRigidBody* blocker = env.cubes()[1];
  env.move(blocker, Vector3d(2, 2, 0.05));  // well out of the way
  env.move(target, on_axis);
  const auto seen = env.target_image();
  EXPECT_TRUE(seen.in_view);
  EXPECT_GT(seen.visible_samples, 36);  // top face and at least one side
  EXPECT_LT(seen.centroid.norm(), 0.05);
  // A cube half-way along the line of sight hides it completely: the COM fallback is used.
  env.move(blocker, cam.eye + 0.5 * (on_axis - cam.eye));
  const auto hidden = env.target_image();
  EXPECT_FALSE(hidden.in_view);
  EXPECT_EQ(hidden.visible_samples, 0);
  EXPECT_LT(hidden.centroid.norm(), 1e-6);  // COM on the optical axis projects to the centre
  // Partly hidden: the visible part's centroid shifts away from the blocker.
  env.move(blocker, cam.eye + 0.5 * (on_axis - cam.eye) + 0.045 * cam.right);
  const auto partial = env.target_image();
  EXPECT_TRUE(partial.in_view);
  EXPECT_LT(partial.visible_samples, seen.visible_samples);
  EXPECT_LT(partial.centroid.x(), seen.centroid.x());
}

TEST(EcmTasks, SameSeedIsBitIdenticalAndSeedsDiffer) {
  for (auto factory : {&make_ecm_reach, &make_mis_orient, &make_static_track, &make_active_track}) {
    auto env = factory();
    auto other = factory();
    const int steps = 150;  // ActiveTrack: 150 of its 500 steps keep this quick
    const uint64_t a = run_episode(*env, 42, steps).digest;
    run_episode(*other, 7, steps);
    EXPECT_EQ(run_episode(*other, 42, steps).digest, a) << env->spec().name;
    EXPECT_EQ(run_episode(*env, 42, steps).digest, a) << env->spec().name;
    EXPECT_NE(run_episode(*env, 43, steps).digest, a) << env->spec().name;
  }
}

TEST(EcmTasks, RejectsBadCalls) {
  for (auto factory : {&make_ecm_reach, &make_mis_orient, &make_static_track, &make_active_track}) {
    auto env = factory();
    const int n = env->spec().act_dim;
    EXPECT_THROW(env->step(VecD::Zero(n)), Error);
    env->reset(0);
    EXPECT_THROW(env->step(VecD::Zero(n + 1)), Error);
    Rng rng(1);
    try {
      env->make_expert(1, rng);
      FAIL() << "perturbation 1 accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no trajectory perturbations"), std::string::npos) << e.what();
    }
    VecD nan = VecD::Zero(n);
    nan[0] = std::nan("");
    EXPECT_FALSE(env->step(nan).finite);
  }
}

// The acceptance numbers: 200 seeded episodes (seeds 0..199) of the clean expert.
TEST(EcmTasks, EcmReachExpertSucceeds200Slow) {
  EcmReachEnv env;
  EXPECT_GE(expert_rate(env, 200), 0.98);
}

TEST(EcmTasks, MisOrientExpertSucceeds200Slow) {
  MisOrientEnv env;
  EXPECT_GE(expert_rate(env, 200), 0.98);
}

TEST(EcmTasks, StaticTrackExpertSucceeds200Slow) {
  StaticTrackEnv env;
  EXPECT_GE(expert_rate(env, 200), 0.98);
}

// 500-step episodes: 20 here; the 200-episode run is DISABLED_ (5-8 min on a shared core), run it with
// --gtest_also_run_disabled_tests --gtest_filter='*ActiveTrackExpert*'.
TEST(EcmTasks, ActiveTrackExpertMeetsRule) {
  ActiveTrackEnv env;
  double mean_return = 0.0;
  EXPECT_GE(expert_rate(env, 20, &mean_return), 0.90);
  // Dense reward 1 - (|c|/2 + 0.1|wz|) per step: a tracking expert collects most of the 500.
  EXPECT_GT(mean_return, 400.0);
}

TEST(EcmTasks, DISABLED_ActiveTrackExpertMeetsRule200Slow) {
  ActiveTrackEnv env;
  EXPECT_GE(expert_rate(env, 200), 0.90);
}

// A policy that does nothing loses the moving target: the success rule is not vacuous.
TEST(EcmTasks, ActiveTrackIdlePolicyFailsRule) {
  ActiveTrackEnv env;
  int successes = 0;
  for (uint64_t seed = 0; seed < 2; ++seed) {
    env.reset(seed);
    StepResult r;
    for (int t = 0; t < env.spec().horizon; ++t) r = env.step(VecD::Zero(3));
    successes += r.success;
  }
  EXPECT_EQ(successes, 0);
}

// Not an assertion on speed (machines differ), only a report in the log.
TEST(EcmTasks, ReportsStepRate) {
  for (auto factory : {&make_ecm_reach, &make_mis_orient, &make_static_track, &make_active_track}) {
    auto env = factory();
    Rng rng(3);
    const int steps = 500;
    const int horizon = env->spec().horizon;
    std::unique_ptr<Expert> expert;
    const auto start = std::chrono::steady_clock::now();
    for (int t = 0; t < steps; ++t) {
      if (t % horizon == 0) {
        env->reset(static_cast<uint64_t>(t));
        expert = env->make_expert(0, rng);
      }
      env->step(expert->act());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("[ %s ] %.1f env steps/s, %.3f ms/step (incl. resets)\n", env->spec().name.c_str(), steps / seconds,
                1e3 * seconds / steps);
  }
}

}  // namespace
}  // namespace dspbench
