// NeedleRegrasp and BiPegTransfer: spec, two-arm grasp mechanism and hand-over, experts and
// determinism.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/bipsm_tasks.hpp"
#include "envs/grasp_tasks.hpp"
#include "envs/tasks.hpp"
#include "tests/envs/digest.hpp"

namespace dspbench {
namespace {

using test_support::Digest;

struct Episode {
  bool final_success = false;
  bool all_finite = true;
  bool deviated = false;
  std::vector<int> holders;  // holder after each step
  uint64_t digest = 0;
};

Episode run_episode(BiPsmEnv& env, uint64_t seed, int perturbation) {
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
    out.all_finite = out.all_finite && r.finite;
    out.holders.push_back(env.holder());
  }
  out.final_success = r.success;
  out.deviated = expert->deviating();
  out.digest = digest.h;
  return out;
}

std::unique_ptr<BiPsmEnv> make_bipsm(const std::string& task) {
  std::unique_ptr<Env> env = make_env(task);
  auto* bi = dynamic_cast<BiPsmEnv*>(env.get());
  if (!bi) return nullptr;
  env.release();
  return std::unique_ptr<BiPsmEnv>(bi);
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
      auto env = make_bipsm(task);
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
  EXPECT_EQ(s.arm, "Bi-PSM");
  // §3.4: two robot states (7 each), object position, object - EEF per arm, two waypoint links
  // (position + Euler each).
  EXPECT_EQ(s.obs_dim, 35);
  EXPECT_EQ(s.goal_dim, 3);
  EXPECT_EQ(s.act_dim, 10);
  EXPECT_EQ(s.horizon, 50);
  ASSERT_EQ(s.perturbations.size(), perturbations.size());
  for (size_t i = 0; i < perturbations.size(); ++i) {
    EXPECT_EQ(s.perturbations[i].number, int(i) + 1);
    EXPECT_EQ(s.perturbations[i].name, perturbations[i]);
    EXPECT_FALSE(s.perturbations[i].description.empty());
  }
}

void expect_observation_layout(BiPsmEnv& env, const StepResult& r) {
  ASSERT_EQ(r.observation.size(), 35);
  ASSERT_EQ(r.desired_goal.size(), 3);
  const Eigen::Vector3d com = env.object_pose().translation();
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(r.observation[i], env.arm(0).eef_position()[i]);
    EXPECT_DOUBLE_EQ(r.observation[7 + i], env.arm(1).eef_position()[i]);
    EXPECT_DOUBLE_EQ(r.observation[14 + i], com[i]);
    EXPECT_DOUBLE_EQ(r.observation[17 + i], com[i] - r.observation[i]);
    EXPECT_DOUBLE_EQ(r.observation[20 + i], com[i] - r.observation[7 + i]);
    EXPECT_DOUBLE_EQ(r.observation[23 + i], env.waypoint_link_pose(0).translation()[i]);
    EXPECT_DOUBLE_EQ(r.observation[29 + i], env.waypoint_link_pose(1).translation()[i]);
  }
  EXPECT_DOUBLE_EQ(r.observation[6], env.arm(0).jaw_angle());
  EXPECT_DOUBLE_EQ(r.observation[13], env.arm(1).jaw_angle());
}

void expect_rejects_unknown_perturbation(const std::string& task) {
  auto env = make_bipsm(task);
  env->reset(1);
  Rng rng(1);
  try {
    env->make_expert(4, rng);
    FAIL() << "no error for perturbation 4";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(task), std::string::npos) << what;
    EXPECT_NE(what.find("3 ("), std::string::npos) << what;
  }
}

// The holder sequence of an episode, with repeats collapsed.
std::vector<int> holder_changes(const std::vector<int>& holders) {
  std::vector<int> out = {BiPsmEnv::kNoHolder};
  for (int h : holders) {
    if (h != out.back()) out.push_back(h);
  }
  return out;
}

// ---------------------------------------------------------------- BiPegTransfer

TEST(BiPegTransfer, SpecMatchesPaper) { expect_spec("BiPegTransfer", {"bad_transfer", "double_grasp", "miss_drop"}); }

TEST(BiPegTransfer, ObservationLayoutAndScene) {
  BiPegTransferEnv env;
  for (uint64_t seed : {1, 2}) {
    const StepResult r = env.reset(seed);
    expect_observation_layout(env, r);
    EXPECT_NEAR(r.observation[0], 2.5, 1e-9);
    EXPECT_NEAR(r.observation[1], 0.25, 1e-9);
    EXPECT_NEAR(r.observation[8], -0.25, 1e-9);
    EXPECT_NEAR(r.observation[9], 3.776, 1e-9);
    // The target rests on the board around a -y peg; the goal is a +y peg.
    const Eigen::Vector3d block = env.object_pose().translation();
    EXPECT_NEAR(block.z(), PegTransferEnv::board_top_z() + 0.03625, 0.002);
    EXPECT_LT((block - PegTransferEnv::peg_position(env.start_peg())).head<2>().norm(), 0.016);
    EXPECT_GE(env.start_peg(), 6);
    EXPECT_LT(env.goal_peg(), 6);
    EXPECT_EQ(r.desired_goal, PegTransferEnv::peg_position(env.goal_peg()));
    EXPECT_EQ(env.holder(), BiPsmEnv::kNoHolder);
    EXPECT_FALSE(r.success);
  }
}

TEST(BiPegTransfer, RejectsUnknownPerturbation) { expect_rejects_unknown_perturbation("BiPegTransfer"); }

TEST(BiPegTransfer, BlockMustSitOnThePegToCount) {
  BiPegTransferEnv env;
  env.reset(4);
  const Eigen::Vector3d goal = env.goal();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Hovering over the peg: not placed.
  pose.translation() = goal + Eigen::Vector3d(0, 0, 0.03);
  env.set_object_pose(pose);
  EXPECT_FALSE(env.success());
  // Released there it slides down the peg onto the board: placed.
  env.settle(120);
  EXPECT_TRUE(env.success());
  // Beside the peg (between the two +y peg rows) it lands on the board, within the z band but not on
  // the peg.
  pose.translation() = goal + Eigen::Vector3d(0, goal.y() < 0.14 ? 0.075 : -0.075, 0.03);
  env.set_object_pose(pose);
  env.settle(120);
  EXPECT_NEAR(env.object_pose().translation().z(), PegTransferEnv::board_top_z() + 0.03625, 0.002);
  EXPECT_FALSE(env.success());
}

// One holder at a time: PSM2 lifts, PSM1 closes on the held block without taking it, PSM2 opens
// and PSM1 takes the block over through its contacts without reopening.
TEST(BiPegTransfer, HandOverHasOneHolderAndReactivatesThroughContact) {
  BiPegTransferEnv env;
  env.reset(7);
  Rng rng(7);
  auto expert = env.make_expert(0, rng);
  std::vector<int> holders;
  bool receiver_rested_on_held_block = false;
  bool took_over_while_closed = false;
  double prev_psm1_jaw = 1.0;
  int prev_holder = BiPsmEnv::kNoHolder;
  for (int t = 0; t < 50; ++t) {
    const VecD a = expert->act();
    env.step(a);
    holders.push_back(env.holder());
    if (env.holder() == 1 && a[4] < 0 && env.jaw_touches_object(0)) receiver_rested_on_held_block = true;
    if (prev_holder == 1 && env.holder() == 0) {
      // PSM2 opened this step; PSM1 was already closing and did not reopen.
      EXPECT_GE(a[9], 0.0);
      EXPECT_LT(prev_psm1_jaw, 0.0);
      EXPECT_LT(a[4], 0.0);
      took_over_while_closed = true;
    }
    prev_holder = env.holder();
    prev_psm1_jaw = a[4];
  }
  EXPECT_TRUE(receiver_rested_on_held_block);
  EXPECT_TRUE(took_over_while_closed);
  EXPECT_EQ(holder_changes(holders), (std::vector<int>{-1, 1, 0, -1}));
  EXPECT_TRUE(env.success());
}

TEST(BiPegTransfer, ReceiverClosingDoesNotStealTheBlock) {
  BiPegTransferEnv env;
  env.reset(8);
  Rng rng(8);
  auto expert = env.make_expert(0, rng);
  // Follow the expert until PSM1's jaws rest on the block PSM2 holds.
  int t = 0;
  for (; t < 50; ++t) {
    const VecD a = expert->act();
    env.step(a);
    if (env.holder() == 1 && env.jaw_touches_object(0)) break;
  }
  ASSERT_LT(t, 50);
  // Both arms keep closing, still: the block stays with PSM2.
  VecD hold = VecD::Zero(10);
  hold[4] = -0.5;
  hold[9] = -0.5;
  for (int k = 0; k < 3; ++k) env.step(hold);
  EXPECT_EQ(env.holder(), 1);
  // PSM2 opens: PSM1 takes over at once and the block does not fall.
  const double z = env.object_pose().translation().z();
  VecD give = hold;
  give[9] = 0.5;
  env.step(give);
  EXPECT_EQ(env.holder(), 0);
  for (int k = 0; k < 3; ++k) env.step(give);
  EXPECT_EQ(env.holder(), 0);
  EXPECT_NEAR(env.object_pose().translation().z(), z, 0.01);
  // PSM1 opens too: the block falls.
  VecD drop = give;
  drop[4] = 0.5;
  env.step(drop);
  EXPECT_EQ(env.holder(), BiPsmEnv::kNoHolder);
  for (int k = 0; k < 3; ++k) env.step(drop);
  EXPECT_LT(env.object_pose().translation().z(), z - 0.1);
}

TEST(BiPegTransfer, SameSeedIsBitIdentical) {
  BiPegTransferEnv a;
  BiPegTransferEnv b;
  const Episode first = run_episode(a, 31, 2);
  run_episode(b, 32, 0);
  const Episode second = run_episode(b, 31, 2);
  // Contact-heavy: a missed grasp, a grasp and a hand-over.
  const std::vector<int> changes = holder_changes(first.holders);
  ASSERT_GE(changes.size(), 4u);
  EXPECT_EQ(std::vector<int>(changes.end() - 3, changes.end()), (std::vector<int>{1, 0, -1}));
  EXPECT_EQ(first.digest, second.digest);
  EXPECT_NE(first.digest, run_episode(a, 32, 2).digest);
}

TEST(BiPegTransfer, CleanExpertSucceeds) {
  // Six blocks make this the slowest task: a small count keeps the test short; the 200-episode
  // figures are in BipsmTasks200.
  const Rate r = success_rate("BiPegTransfer", 0, 16);
  EXPECT_EQ(r.finite, r.episodes);
  EXPECT_EQ(r.deviated, 0);
  EXPECT_GE(r.successes, 16);  // >= 98 %
}

TEST(BiPegTransfer, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  const Rate bad_transfer = success_rate("BiPegTransfer", 1, 6);
  const Rate double_grasp = success_rate("BiPegTransfer", 2, 6);
  const Rate miss_drop = success_rate("BiPegTransfer", 3, 6);
  EXPECT_EQ(bad_transfer.deviated, 6);
  EXPECT_EQ(double_grasp.deviated, 6);
  EXPECT_EQ(miss_drop.deviated, 6);
  EXPECT_GE(bad_transfer.successes, 5);  // >= 80 %
  EXPECT_GE(double_grasp.successes, 5);
  EXPECT_EQ(miss_drop.successes, 0);  // <= 10 %
}

// ---------------------------------------------------------------- NeedleRegrasp

TEST(NeedleRegrasp, SpecMatchesPaper) { expect_spec("NeedleRegrasp", {"bad_transfer", "didnt_grasp", "wrong_goal"}); }

TEST(NeedleRegrasp, StartsHeldByPsm1InPitchMode) {
  NeedleRegraspEnv env;
  for (uint64_t seed : {1, 2, 3}) {
    const StepResult r = env.reset(seed);
    expect_observation_layout(env, r);
    EXPECT_GE(env.setup_attempts(), 1);
    EXPECT_EQ(env.holder(), 0);
    // Arms at their workspace centres, jaws pointing +x.
    EXPECT_NEAR(r.observation[7], 2.875, 1e-3);
    EXPECT_NEAR(r.observation[8], -0.225, 1e-3);
    EXPECT_NEAR(r.observation[9], 3.651, 1e-3);
    EXPECT_NEAR(r.observation[11], -90 * psm::kDeg, 1e-3);
    // The needle sits in PSM1's workspace, in a vertical plane, link 5 near PSM1's tip.
    const Eigen::Vector3d link5 = env.waypoint_link_pose(1).translation();
    EXPECT_LT((link5 - env.arm(0).tip_position()).norm(), 0.02);
    EXPECT_GT(env.object_pose().translation().y(), 0.1);
    EXPECT_NEAR(r.desired_goal.y(), -0.225, 0.15);
    EXPECT_FALSE(r.success);
  }
}

TEST(NeedleRegrasp, RejectsUnknownPerturbation) { expect_rejects_unknown_perturbation("NeedleRegrasp"); }

TEST(NeedleRegrasp, Link4MustReachTheGoal) {
  NeedleRegraspEnv env;
  env.reset(4);
  const Eigen::Isometry3d com = env.object_pose();
  const Eigen::Vector3d link4 = env.achieved_goal();
  auto shifted = [&](const Eigen::Vector3d& target) {
    Eigen::Isometry3d p = com;
    p.translation() += target - link4;
    return p;
  };
  env.set_object_pose(shifted(env.goal() + Eigen::Vector3d(0, 0, 0.02)));
  EXPECT_TRUE(env.success());
  env.set_object_pose(shifted(env.goal() + Eigen::Vector3d(0.02, 0.02, 0)));
  EXPECT_FALSE(env.success());
  // Released at the goal it falls to the table: no success.
  env.set_object_pose(shifted(env.goal()));
  EXPECT_TRUE(env.success());
  env.settle(240);
  EXPECT_FALSE(env.success());
  EXPECT_LT(env.object_pose().translation().z(), 3.45);
}

TEST(NeedleRegrasp, HandOverHasOneHolderAndReactivatesThroughContact) {
  NeedleRegraspEnv env;
  const Episode e = run_episode(env, 5, 0);
  EXPECT_EQ(holder_changes(e.holders), (std::vector<int>{-1, 0, 1}));
  EXPECT_TRUE(e.final_success);
}

TEST(NeedleRegrasp, SameSeedIsBitIdentical) {
  NeedleRegraspEnv a;
  NeedleRegraspEnv b;
  const Episode first = run_episode(a, 11, 1);
  run_episode(b, 12, 0);
  EXPECT_EQ(first.digest, run_episode(b, 11, 1).digest);
  EXPECT_NE(first.digest, run_episode(a, 12, 1).digest);
}

TEST(NeedleRegrasp, CleanExpertSucceeds) {
  const Rate r = success_rate("NeedleRegrasp", 0, 100);
  EXPECT_EQ(r.finite, r.episodes);
  EXPECT_EQ(r.deviated, 0);
  EXPECT_GE(r.successes, 98);
}

TEST(NeedleRegrasp, PerturbedExpertsDeviateAndBehaveAsLabelled) {
  const Rate bad_transfer = success_rate("NeedleRegrasp", 1, 40);
  const Rate didnt_grasp = success_rate("NeedleRegrasp", 2, 40);
  const Rate wrong_goal = success_rate("NeedleRegrasp", 3, 40);
  EXPECT_EQ(bad_transfer.deviated, 40);
  EXPECT_EQ(didnt_grasp.deviated, 40);
  EXPECT_EQ(wrong_goal.deviated, 40);
  EXPECT_GE(bad_transfer.successes, 32);
  EXPECT_LE(didnt_grasp.successes, 4);
  EXPECT_LE(wrong_goal.successes, 4);
}

// ---------------------------------------------------------------- 200-episode acceptance

// The full 200-episode acceptance of every variant, skipped unless DSPBENCH_LONG_TESTS is set:
// DSPBENCH_LONG_TESTS=1 envs_tests --gtest_filter='BipsmTasks200.*'
TEST(BipsmTasks200, AllVariants) {
  if (!std::getenv("DSPBENCH_LONG_TESTS")) GTEST_SKIP() << "set DSPBENCH_LONG_TESTS=1 to run";
  struct Case {
    const char* task;
    int perturbation;
    bool recovers;
  };
  const Case cases[] = {{"BiPegTransfer", 0, true},  {"BiPegTransfer", 1, true},  {"BiPegTransfer", 2, true},
                        {"BiPegTransfer", 3, false}, {"NeedleRegrasp", 0, true},  {"NeedleRegrasp", 1, true},
                        {"NeedleRegrasp", 2, false}, {"NeedleRegrasp", 3, false}};
  for (const Case& c : cases) {
    const Rate r = success_rate(c.task, c.perturbation, 200);
    EXPECT_EQ(r.finite, 200) << c.task << " " << c.perturbation;
    EXPECT_EQ(r.deviated, c.perturbation == 0 ? 0 : 200) << c.task << " " << c.perturbation;
    if (c.perturbation == 0) {
      EXPECT_GE(r.successes, 196) << c.task;
    } else if (c.recovers) {
      EXPECT_GE(r.successes, 160) << c.task << " " << c.perturbation;
    } else {
      EXPECT_LE(r.successes, 20) << c.task << " " << c.perturbation;
    }
  }
}

}  // namespace
}  // namespace dspbench
