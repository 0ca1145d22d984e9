// GauzeRetrieve, NeedlePick, PegTransfer: spec, grasp mechanism, experts and determinism.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "tests/envs/digest.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using test_support::Digest;

struct Episode {
  bool final_success = false;
  bool all_finite = true;
  bool deviated = false;
  bool attached = false;
  uint64_t digest = 0;
};

Episode run_episode(Env& env, uint64_t seed, int perturbation) {
  Episode out;
  Digest digest;
  StepResult r = env.reset(seed);
  digest.add(r.observation);
  digest.add(env.state_vector());
  Rng rng(seed + 1000);
  auto expert = env.make_expert(perturbation, rng);
  auto* grasp = dynamic_cast<PsmGraspEnv*>(&env);
  for (int t = 0; t < env.spec().horizon; ++t) {
    r = env.step(expert->act());
    digest.add(r.observation);
    digest.add(r.desired_goal);
    digest.add(env.state_vector());
    out.all_finite = out.all_finite && r.finite;
    out.attached = out.attached || (grasp && grasp->grasp_attached());
  }
  out.final_success = r.success;
  out.deviated = expert->deviating();
  out.digest = digest.h;
  return out;
}

struct Rate {
  int successes = 0;
  int deviated = 0;
  int finite = 0;
  int episodes = 0;
};

// Episodes [0, n) of one expert variant over two threads (one env per thread).
Rate success_rate(const std::string& task, int perturbation, int n) {
  constexpr int kThreads = 2;
  std::vector<Rate> parts(kThreads);
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) {
    threads.emplace_back([&, k] {
      auto env = make_env(task);
      for (int seed = k; seed < n; seed += kThreads) {
        const Episode e = run_episode(*env, uint64_t(seed), perturbation);
        parts[k].successes += e.final_success;
        parts[k].deviated += e.deviated;
        parts[k].finite += e.all_finite;
        ++parts[k].episodes;
      }
    });
  }
  for (auto& t : threads) t.join();
  Rate total;
  for (const Rate& p : parts) {
    total.successes += p.successes;
    total.deviated += p.deviated;
    total.finite += p.finite;
    total.episodes += p.episodes;
  }
  return total;
}

void expect_spec(const std::string& task, const std::vector<std::string>& perturbations) {
  const TaskSpec& s = task_spec(task);
  EXPECT_EQ(s.name, task);
  EXPECT_EQ(s.arm, "PSM");
  EXPECT_EQ(s.obs_dim, 19);
  EXPECT_EQ(s.goal_dim, 3);
  EXPECT_EQ(s.act_dim, 5);
  EXPECT_EQ(s.horizon, 50);
  ASSERT_EQ(s.perturbations.size(), perturbations.size());
  for (size_t i = 0; i < perturbations.size(); ++i) {
    EXPECT_EQ(s.perturbations[i].number, int(i) + 1);
    EXPECT_EQ(s.perturbations[i].name, perturbations[i]);
    EXPECT_FALSE(s.perturbations[i].description.empty());
  }
}

// ---------------------------------------------------------------- NeedlePick

TEST(NeedlePick, SpecMatchesPaper) { expect_spec("NeedlePick", {"double_grasp", "didnt_grasp", "wrong_goal"}); }

TEST(NeedlePick, ObservationLayout) {
  NeedlePickEnv env;
  const StepResult r = env.reset(3);
  ASSERT_EQ(r.observation.size(), 19);
  ASSERT_EQ(r.desired_goal.size(), 3);
  EXPECT_NEAR(r.observation[0], 2.5, 1e-9);
  EXPECT_NEAR(r.observation[1], 0.25, 1e-9);
  EXPECT_NEAR(r.observation[2], 3.601, 1e-9);
  const Eigen::Vector3d com = env.object_pose().translation();
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(r.observation[7 + i], com[i]);
    EXPECT_DOUBLE_EQ(r.observation[10 + i], com[i] - r.observation[i]);
    EXPECT_DOUBLE_EQ(r.observation[13 + i], env.waypoint_link_pose().translation()[i]);
  }
  EXPECT_NEAR(r.desired_goal.z(), 3.576, 1e-12);
}

TEST(NeedlePick, RejectsUnknownPerturbation) {
  NeedlePickEnv env;
  env.reset(1);
  Rng rng(1);
  EXPECT_THROW(env.make_expert(4, rng), Error);
}

TEST(NeedlePick, CleanExpertSucceeds) {
  const Rate r = success_rate("NeedlePick", 0, 100);
  EXPECT_EQ(r.finite, r.episodes);
  EXPECT_EQ(r.deviated, 0);
  EXPECT_GE(r.successes, 98);
}

TEST(NeedlePick, ReleasedNeedleFalls) {
  NeedlePickEnv env;
  env.reset(5);
  Rng rng(5);
  auto expert = env.make_expert(0, rng);
  for (int t = 0; t < 50; ++t) env.step(expert->act());
  ASSERT_TRUE(env.grasp_attached());
  ASSERT_TRUE(env.success());
  const double held_z = env.object_pose().translation().z();
  VecD open = VecD::Zero(5);
  open[4] = 1.0;
  env.step(open);
  EXPECT_FALSE(env.grasp_activated());
  EXPECT_FALSE(env.grasp_attached());
  for (int t = 0; t < 4; ++t) env.step(open);
  // It fell back onto the pad (~0.17 below the goal).
  EXPECT_LT(env.object_pose().translation().z(), held_z - 0.1);
  EXPECT_FALSE(env.success());
}

TEST(NeedlePick, SameSeedIsBitIdentical) {
  NeedlePickEnv a;
  NeedlePickEnv b;
  const Episode first = run_episode(a, 11, 1);  // double_grasp: contact-heavy
  run_episode(b, 12, 0);
  const Episode second = run_episode(b, 11, 1);
  EXPECT_TRUE(first.attached);
  EXPECT_EQ(first.digest, second.digest);
  EXPECT_NE(first.digest, run_episode(a, 12, 1).digest);
}

TEST(NeedlePick, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  const Rate double_grasp = success_rate("NeedlePick", 1, 40);
  const Rate didnt_grasp = success_rate("NeedlePick", 2, 40);
  const Rate wrong_goal = success_rate("NeedlePick", 3, 40);
  EXPECT_EQ(double_grasp.deviated, 40);
  EXPECT_EQ(didnt_grasp.deviated, 40);
  EXPECT_EQ(wrong_goal.deviated, 40);
  EXPECT_GE(double_grasp.successes, 32);
  EXPECT_LE(didnt_grasp.successes, 4);
  EXPECT_LE(wrong_goal.successes, 4);
}

// ---------------------------------------------------------------- GauzeRetrieve

TEST(GauzeRetrieve, SpecMatchesPaper) { expect_spec("GauzeRetrieve", {"double_grasp", "didnt_grasp", "wrong_goal"}); }

TEST(GauzeRetrieve, GauzeSettlesOnTrayFloor) {
  GauzeRetrieveEnv env;
  for (uint64_t seed : {1, 2, 3}) {
    const StepResult r = env.reset(seed);
    ASSERT_EQ(r.observation.size(), 19);
    // Box half height 0.0075 above the floor.
    EXPECT_NEAR(env.object_pose().translation().z(), GauzeRetrieveEnv::floor_top_z() + 0.0075, 0.001);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(r.observation[13 + i], r.observation[7 + i]);
    EXPECT_NEAR(r.desired_goal.z(), 3.626, 1e-12);
  }
}

TEST(GauzeRetrieve, CleanExpertSucceeds) {
  const Rate r = success_rate("GauzeRetrieve", 0, 100);
  EXPECT_EQ(r.finite, r.episodes);
  EXPECT_EQ(r.deviated, 0);
  // A few goals (sigma 0.1, unclipped as in SurRoL) fall outside the reachable box.
  EXPECT_GE(r.successes, 97);
}

TEST(GauzeRetrieve, ReleasedGauzeFalls) {
  GauzeRetrieveEnv env;
  env.reset(2);
  Rng rng(2);
  auto expert = env.make_expert(0, rng);
  for (int t = 0; t < 50; ++t) env.step(expert->act());
  ASSERT_TRUE(env.grasp_attached());
  VecD open = VecD::Zero(5);
  open[4] = 0.5;
  env.step(open);
  EXPECT_FALSE(env.grasp_attached());
  for (int t = 0; t < 4; ++t) env.step(open);
  EXPECT_NEAR(env.object_pose().translation().z(), GauzeRetrieveEnv::floor_top_z() + 0.0075, 0.01);
}

TEST(GauzeRetrieve, SameSeedIsBitIdentical) {
  GauzeRetrieveEnv a;
  GauzeRetrieveEnv b;
  const Episode first = run_episode(a, 21, 1);
  run_episode(b, 3, 2);
  EXPECT_TRUE(first.attached);
  EXPECT_EQ(first.digest, run_episode(b, 21, 1).digest);
}

TEST(GauzeRetrieve, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  const Rate double_grasp = success_rate("GauzeRetrieve", 1, 40);
  const Rate didnt_grasp = success_rate("GauzeRetrieve", 2, 40);
  const Rate wrong_goal = success_rate("GauzeRetrieve", 3, 40);
  EXPECT_EQ(double_grasp.deviated, 40);
  EXPECT_EQ(didnt_grasp.deviated, 40);
  EXPECT_EQ(wrong_goal.deviated, 40);
  EXPECT_GE(double_grasp.successes, 32);
  EXPECT_LE(didnt_grasp.successes, 4);
  EXPECT_LE(wrong_goal.successes, 4);
}

// ---------------------------------------------------------------- PegTransfer

TEST(PegTransfer, SpecMatchesPaper) { expect_spec("PegTransfer", {"bad_drag", "double_grasp", "miss_drop"}); }

TEST(PegTransfer, BlocksSettleAroundTheirPegs) {
  PegTransferEnv env;
  for (uint64_t seed : {1, 2, 3}) {
    const StepResult r = env.reset(seed);
    ASSERT_EQ(r.observation.size(), 19);
    const Eigen::Vector3d block = env.object_pose().translation();
    const Eigen::Vector3d peg = PegTransferEnv::peg_position(env.start_peg());
    // Resting on the board (half height 0.03625) with the peg through its hole.
    EXPECT_NEAR(block.z(), PegTransferEnv::board_top_z() + 0.03625, 0.002) << "seed " << seed;
    EXPECT_LT((block - peg).head<2>().norm(), 0.016) << "seed " << seed;
    EXPECT_GE(env.start_peg(), 6);
    EXPECT_LT(env.goal_peg(), 6);
    EXPECT_EQ(r.desired_goal, PegTransferEnv::peg_position(env.goal_peg()));
    EXPECT_FALSE(env.success());
  }
}

TEST(PegTransfer, BlockMustSitOnThePegToCount) {
  PegTransferEnv env;
  env.reset(4);
  const Eigen::Vector3d goal = env.goal();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Hovering over the peg, 0.03 above its frame: not placed yet.
  pose.translation() = goal + Eigen::Vector3d(0, 0, 0.03);
  env.set_object_pose(pose);
  EXPECT_FALSE(env.success());
  // Released there it slides down the peg onto the board: placed.
  env.settle(120);
  EXPECT_TRUE(env.success());
  EXPECT_NEAR(env.object_pose().translation().z(), PegTransferEnv::board_top_z() + 0.03625, 0.002);
  // Dropped beside the peg it lands on the board, within the z band but not on the peg.
  pose.translation() = goal + Eigen::Vector3d(0.06, 0, 0.03);
  env.set_object_pose(pose);
  env.settle(120);
  EXPECT_NEAR(env.object_pose().translation().z(), PegTransferEnv::board_top_z() + 0.03625, 0.002);
  EXPECT_FALSE(env.success());
}

TEST(PegTransfer, CleanExpertSucceeds) {
  const Rate r = success_rate("PegTransfer", 0, 100);
  EXPECT_EQ(r.finite, r.episodes);
  EXPECT_EQ(r.deviated, 0);
  EXPECT_GE(r.successes, 98);
}

TEST(PegTransfer, ReleasedBlockFalls) {
  PegTransferEnv env;
  env.reset(6);
  Rng rng(6);
  auto expert = env.make_expert(0, rng);
  // Up to the transport phase: grasped and lifted high above the board.
  for (int t = 0; t < 25 && !env.lifted(); ++t) env.step(expert->act());
  for (int t = 0; t < 3; ++t) env.step(expert->act());
  ASSERT_TRUE(env.grasp_attached());
  const double held_z = env.object_pose().translation().z();
  ASSERT_GT(held_z, PegTransferEnv::board_top_z() + 0.1);
  VecD open = VecD::Zero(5);
  env.step(open);  // jaw 0 = open
  EXPECT_FALSE(env.grasp_attached());
  for (int t = 0; t < 3; ++t) env.step(open);
  EXPECT_LT(env.object_pose().translation().z(), held_z - 0.1);
}

TEST(PegTransfer, SameSeedIsBitIdentical) {
  PegTransferEnv a;
  PegTransferEnv b;
  const Episode first = run_episode(a, 31, 2);
  run_episode(b, 32, 0);
  EXPECT_TRUE(first.attached);
  EXPECT_EQ(first.digest, run_episode(b, 31, 2).digest);
}

TEST(PegTransfer, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  const Rate bad_drag = success_rate("PegTransfer", 1, 20);
  const Rate double_grasp = success_rate("PegTransfer", 2, 20);
  const Rate miss_drop = success_rate("PegTransfer", 3, 20);
  EXPECT_EQ(bad_drag.deviated, 20);
  EXPECT_EQ(double_grasp.deviated, 20);
  EXPECT_EQ(miss_drop.deviated, 20);
  EXPECT_GE(bad_drag.successes, 16);
  EXPECT_GE(double_grasp.successes, 16);
  EXPECT_LE(miss_drop.successes, 2);
}

// ---------------------------------------------------------------- 200-episode acceptance

// The full 200-episode acceptance of every expert variant (about a minute on 2 cores), skipped
// unless DSPBENCH_LONG_TESTS is set: DSPBENCH_LONG_TESTS=1 envs_tests --gtest_filter='GraspTasks200.*'
TEST(GraspTasks200, AllVariants) {
  if (!std::getenv("DSPBENCH_LONG_TESTS")) GTEST_SKIP() << "set DSPBENCH_LONG_TESTS=1 to run";
  struct Case {
    const char* task;
    int perturbation;
    bool recovers;
  };
  const Case cases[] = {{"NeedlePick", 0, true},    {"NeedlePick", 1, true},    {"NeedlePick", 2, false},
                        {"NeedlePick", 3, false},   {"GauzeRetrieve", 0, true}, {"GauzeRetrieve", 1, true},
                        {"GauzeRetrieve", 2, false}, {"GauzeRetrieve", 3, false}, {"PegTransfer", 0, true},
                        {"PegTransfer", 1, true},   {"PegTransfer", 2, true},   {"PegTransfer", 3, false}};
  for (const Case& c : cases) {
    const Rate r = success_rate(c.task, c.perturbation, 200);
    EXPECT_EQ(r.finite, 200) << c.task << " " << c.perturbation;
    EXPECT_EQ(r.deviated, c.perturbation == 0 ? 0 : 200) << c.task << " " << c.perturbation;
    if (c.perturbation == 0) {
      EXPECT_GE(r.successes, 196) << c.task;  // >= 98 %
    } else if (c.recovers) {
      EXPECT_GE(r.successes, 160) << c.task << " " << c.perturbation;  // >= 80 %
    } else {
      EXPECT_LE(r.successes, 20) << c.task << " " << c.perturbation;  // <= 10 %
    }
  }
}

}  // namespace
}  // namespace dspbench
