#include "data/demonstrations.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <set>

#include "core/dataset_file.hpp"
#include "core/error.hpp"
#include "envs/env.hpp"
#include "tests/data/demo_compare.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

using test_support::expect_same_demos;

DemoOptions needle_reach(int clean, int perturbed, const std::string& noise, int threads = 1) {
  DemoOptions o;
  o.task = "NeedleReach";
  o.clean_episodes = clean;
  o.perturbed_episodes = perturbed;
  o.noise = noise;
  o.seed = 3;
  o.threads = threads;
  return o;
}

TEST(Demonstrations, CleanEpisodesAreFullAndUnlabelled) {
  const DemoSet d = generate_demonstrations(needle_reach(4, 0, "none"));
  const TaskSpec& spec = task_spec("NeedleReach");
  EXPECT_EQ(d.clean.size(), 4 * spec.horizon);
  EXPECT_EQ(d.clean.input_dim(), spec.obs_dim + spec.goal_dim);
  EXPECT_EQ(d.clean.act_dim(), spec.act_dim);
  EXPECT_EQ(d.clean.perturbed_count(), 0);
  EXPECT_EQ(d.clean.episodes, 4);
  EXPECT_EQ(d.perturbed.size(), 0);
  EXPECT_LE(d.clean.actions.maxCoeff(), 1.0f);
  EXPECT_GE(d.clean.actions.minCoeff(), -1.0f);
}

TEST(Demonstrations, PerturbedShareOfStepsIsLabelled) {
  const DemoSet d = generate_demonstrations(needle_reach(1, 20, "gaussian"));
  const TaskSpec& spec = task_spec("NeedleReach");
  ASSERT_EQ(d.perturbed.size(), 20 * spec.horizon);
  // 20% of the 50 steps get noise; a step is labelled when its executed action changed
  // (all 5 dimensions untouched has probability 1/32).
  const double labelled = double(d.perturbed.perturbed_count()) / d.perturbed.size();
  EXPECT_GT(labelled, 0.17);
  EXPECT_LE(labelled, 0.20 + 1e-9);
  for (uint8_t f : d.perturbed.from_perturbed) EXPECT_EQ(f, 1);
}

TEST(Demonstrations, TheExecutedNoisyActionDrivesTheNextObservation) {
  // The clean expert's action in NeedleReach zeroes dims 3-4 and max-normalises dims 0-2 to ≤ 0.3,
  // so a recorded action outside that set can only be the noisy one that was executed.
  const DemoSet d = generate_demonstrations(needle_reach(1, 5, "uniform"));
  int noisy_rows = 0, checked = 0;
  for (int i = 0; i < d.perturbed.size(); ++i) {
    if (!d.perturbed.perturbed[i]) continue;
    ++noisy_rows;
    const bool off_expert = d.perturbed.actions.row(i).head(3).cwiseAbs().maxCoeff() > 0.3f + 1e-6f ||
                            d.perturbed.actions.row(i).tail(2).cwiseAbs().maxCoeff() > 0.0f;
    const bool last_of_episode = i + 1 == d.perturbed.size() || d.perturbed.episode[i + 1] != d.perturbed.episode[i];
    if (off_expert && !last_of_episode) {
      // The EEF moved by (recorded Δxyz clipped to the workspace) × 0.05 world units.
      const Eigen::Vector3f moved = d.perturbed.inputs.row(i + 1).head(3) - d.perturbed.inputs.row(i).head(3);
      const Eigen::Vector3f commanded = 0.05f * d.perturbed.actions.row(i).head(3);
      EXPECT_LT((moved - commanded).norm(), 0.02f) << "row " << i;
      ++checked;
    }
  }
  EXPECT_GT(noisy_rows, 0);
  EXPECT_GT(checked, 5);
}

TEST(Demonstrations, IndependentOfThreadCount) {
  const DemoSet one = generate_demonstrations(needle_reach(6, 6, "poisson", 1));
  const DemoSet two = generate_demonstrations(needle_reach(6, 6, "poisson", 2));
  EXPECT_TRUE(one.clean.inputs == two.clean.inputs);
  EXPECT_TRUE(one.clean.actions == two.clean.actions);
  EXPECT_TRUE(one.perturbed.inputs == two.perturbed.inputs);
  EXPECT_TRUE(one.perturbed.actions == two.perturbed.actions);
  EXPECT_EQ(one.perturbed.perturbed, two.perturbed.perturbed);
}

// perturbed_kept = "successful" (SurRoL's generator's rule): under action-level noise D̃ keeps the
// first Ñ attempts that succeed at some step, the same for any thread count; trajectory-level
// D̃ is kept whole, and the selection says so.
TEST(Demonstrations, ASuccessFilteredPerturbedSetKeepsOnlyEpisodesThatSucceed) {
  DemoOptions o;
  o.task = "NeedlePick";
  o.clean_episodes = 1;
  o.perturbed_episodes = 6;
  o.noise = "gaussian";
  o.seed = 1;
  const DemoSet all = generate_demonstrations(o);
  EXPECT_EQ(all.perturbed_selection, "all");
  EXPECT_EQ(all.perturbed_attempts, 6);
  o.perturbed_kept = "successful";
  const DemoSet kept = generate_demonstrations(o);
  o.threads = 2;
  const DemoSet kept2 = generate_demonstrations(o);
  EXPECT_EQ(kept.perturbed.inputs, kept2.perturbed.inputs);
  EXPECT_EQ(kept.perturbed.actions, kept2.perturbed.actions);
  EXPECT_EQ(kept.perturbed.episodes, 6);
  EXPECT_EQ(kept.perturbed_selection, "successful at some step");
  // Under executed Gaussian noise most NeedlePick episodes time out, so more attempts are needed.
  EXPECT_GT(kept.perturbed_attempts, 6);
  EXPECT_LT(all.perturbed_success_rate, 1.0);
  // Kept by success at some step; the final-step rate is what the row reports.
  EXPECT_GT(kept.perturbed_success_rate, all.perturbed_success_rate);
  // Attempt k uses D̃'s scene k: an episode that succeeds in `all` is kept as it was.
  for (int e = 0; e < all.perturbed.episodes; ++e) {
    if (!all.perturbed_final_success[e]) continue;
    EXPECT_EQ(all.perturbed.inputs.row(e * 50), kept.perturbed.inputs.row(0));  // the first success, first
    break;
  }
  o.noise = "type2";  // didnt_grasp never succeeds: kept whole
  o.threads = 1;
  const DemoSet traj = generate_demonstrations(o);
  EXPECT_EQ(traj.perturbed.episodes, 6);
  EXPECT_EQ(traj.perturbed_attempts, 6);
  EXPECT_EQ(traj.perturbed_selection, "all (trajectory-level: kept whole)");
  o.noise = "gaussian";
  o.perturbed_kept = "some";
  EXPECT_EQ(testing::error_text([&] { generate_demonstrations(o); }),
            "perturbed_kept must be 'all' or 'successful', got 'some'");
}

// Every generated transition says what the expert did there: NeedlePick's expert closes its jaw
// once per episode (at a waypoint switch) and switches waypoints a few times.
TEST(Demonstrations, TransitionsRecordTheExpertsJawChangesAndWaypointSwitches) {
  DemoOptions o;
  o.task = "NeedlePick";
  o.clean_episodes = 3;
  o.seed = 2;
  const DemoSet d = generate_demonstrations(o);
  ASSERT_EQ(d.clean.expert_event.size(), static_cast<size_t>(d.clean.size()));
  for (int e = 0; e < 3; ++e) {
    int jaw = 0, switches = 0;
    for (int i = 0; i < d.clean.size(); ++i) {
      if (d.clean.episode[i] != e) continue;
      jaw += (d.clean.expert_event[i] & kJawChange) ? 1 : 0;
      switches += (d.clean.expert_event[i] & kWaypointSwitch) ? 1 : 0;
      if (d.clean.expert_event[i] & kJawChange) {
        EXPECT_TRUE(d.clean.expert_event[i] & kWaypointSwitch);  // the jaw changes where a waypoint starts
        EXPECT_LT(d.clean.actions(i, 4), 0.0f);                   // and closes
        EXPECT_GT(d.clean.actions(i - 1, 4), 0.0f);
      }
    }
    EXPECT_EQ(jaw, 1) << "episode " << e;
    EXPECT_GE(switches, 2) << "episode " << e;
  }
  // A concatenation with a set that has no events marks those rows unknown.
  Dataset bare = d.clean;
  bare.expert_event.clear();
  const Dataset mix = d.clean.concatenated(bare);
  EXPECT_EQ(mix.expert_event.back(), kEventUnknown);
  EXPECT_EQ(mix.expert_event.front(), d.clean.expert_event.front());
}

TEST(Demonstrations, EvaluationSeedsAreDisjointFromDemonstrationSeeds) {
  std::set<uint64_t> demo;
  for (uint64_t i = 0; i < 2000; ++i) {
    demo.insert(episode_seed(1, "demo.clean", i));
    demo.insert(episode_seed(1, "demo.perturbed", i));
  }
  for (uint64_t i = 0; i < 2000; ++i) EXPECT_EQ(demo.count(episode_seed(1, "eval", i)), 0u);
}

TEST(Demonstrations, PerEpisodeStatisticsGiveTheStatisticsOfAFileSubset) {
  const DemoSet all = generate_demonstrations(needle_reach(3, 4, "gaussian"));
  ASSERT_EQ(all.clean_attempt_ends.size(), 3u);
  EXPECT_EQ(all.clean_attempt_ends.back(), all.clean_attempts);
  for (size_t i = 1; i < all.clean_attempt_ends.size(); ++i)
    EXPECT_GT(all.clean_attempt_ends[i], all.clean_attempt_ends[i - 1]);
  ASSERT_EQ(all.perturbed_final_success.size(), 4u);
  int successes = 0;
  for (uint8_t s : all.perturbed_final_success) successes += s;
  EXPECT_DOUBLE_EQ(all.perturbed_success_rate, successes / 4.0);
  EXPECT_EQ(all.source, "generated");

  DatasetFile file = dataset_file_of(all, needle_reach(3, 4, "gaussian"));
  EXPECT_EQ(file.seed, 3u);
  EXPECT_EQ(file.clean_attempt_ends, all.clean_attempt_ends);
  file.digest = "0123456789abcdef";  // read_dataset_file's part

  // A subset has the statistics generating that many episodes gives.
  const DemoSet fewer = generate_demonstrations(needle_reach(2, 1, "gaussian"));
  const DemoSet subset = demos_from_file(file, 2, 1, "reach.dataset");
  EXPECT_EQ(subset.clean.inputs, fewer.clean.inputs);
  EXPECT_EQ(subset.perturbed.actions, fewer.perturbed.actions);
  EXPECT_EQ(subset.clean_attempts, fewer.clean_attempts);
  EXPECT_DOUBLE_EQ(subset.perturbed_success_rate, fewer.perturbed_success_rate);
  EXPECT_EQ(subset.non_finite_episodes, -1);  // counted per file only
  EXPECT_EQ(subset.source, "dataset reach.dataset fnv1a64=0123456789abcdef seed=3 clean=2/3 perturbed=1/4");
  EXPECT_EQ(demos_from_file(file, 3, 4, "reach.dataset").non_finite_episodes, all.non_finite_episodes);

  // Without the per-episode lines (an older file) a subset's statistics are unknown, not the file's.
  file.clean_attempt_ends.clear();
  file.perturbed_final_success.clear();
  const DemoSet unknown = demos_from_file(file, 2, 1, "reach.dataset");
  EXPECT_EQ(unknown.clean_attempts, -1);
  EXPECT_TRUE(std::isnan(unknown.perturbed_success_rate));
  const DemoSet whole = demos_from_file(file, 3, 4, "reach.dataset");
  EXPECT_EQ(whole.clean_attempts, all.clean_attempts);
  EXPECT_DOUBLE_EQ(whole.perturbed_success_rate, all.perturbed_success_rate);
  EXPECT_EQ(demos_from_file(file, 0, 0, "reach.dataset").clean_attempts, 0);
}

// The sweep generates D once per (task, seed) and D̃ once per (task, noise, seed), at the largest
// counts, and gives each cell a prefix (benchmark/demo_cache.hpp): demo_prefix must be the set,
// and the statistics, that generating exactly that many gives; for every kind of D̃.
TEST(Demonstrations, APrefixOfLargerSetsIsTheSetGeneratedForThatMany) {
  struct Case {
    std::string task, noise, kept;
  };
  // NeedlePick: clean attempts fail now and then, and most perturbed ones under a success filter.
  for (const Case& c : {Case{"NeedlePick", "gaussian", "successful"}, Case{"NeedleReach", "uniform", "all"},
                        Case{"NeedleReach", "type1", "successful"}}) {
    DemoOptions o;
    o.task = c.task;
    o.seed = 4;
    o.noise = c.noise;
    o.perturbed_kept = c.kept;
    auto generated = [&](int clean, int perturbed) {
      DemoOptions x = o;
      x.clean_episodes = clean;
      x.perturbed_episodes = perturbed;
      if (perturbed == 0) x.noise = "none";
      return generate_demonstrations(x);
    };
    const DemoSet clean = generated(4, 0), perturbed = generated(0, 4);
    if (c.task == "NeedlePick") {
      EXPECT_GT(perturbed.perturbed_attempts, 4) << "the success filter was never used";
    }
    for (const auto& [n, m] : {std::pair{4, 4}, std::pair{2, 1}, std::pair{0, 3}, std::pair{3, 0}, std::pair{1, 4}}) {
      const std::string what = c.task + " " + c.noise + " " + c.kept + " (" + std::to_string(n) + "," + std::to_string(m) + ")";
      // A count of 0 takes its prefix of a set with no episodes (the sweep's DemoCache does the same).
      const DemoSet none = generated(0, 0);
      const std::optional<DemoSet> prefix =
          demo_prefix(n ? clean : none, m ? perturbed : none, n, m, o.max_attempts_per_episode);
      ASSERT_TRUE(prefix.has_value()) << what;
      expect_same_demos(*prefix, generated(n, m), what);
    }
  }
}

// The statistics come from the per-episode records, and a prefix that generating that many could
// not have collected within its attempt guard is refused (the caller generates it, to the error).
TEST(Demonstrations, APrefixTakesItsOwnStatisticsAndItsOwnAttemptGuard) {
  auto episodes = [](int n, bool from_perturbed) {
    Dataset d;
    d.inputs = MatRM::Zero(n, 2);
    d.actions = MatRM::Zero(n, 1);
    for (int i = 0; i < n; ++i) {
      d.perturbed.push_back(0);
      d.from_perturbed.push_back(from_perturbed);
      d.episode.push_back(i);
      d.expert_event.push_back(0);
    }
    d.episodes = n;
    return d;
  };
  DemoSet clean;
  clean.clean = episodes(2, false);
  clean.clean_attempt_ends = {3, 50};
  clean.clean_non_finite_ends = {1, 4};
  clean.clean_attempts = 50;
  DemoSet perturbed;
  perturbed.perturbed = episodes(3, true);
  perturbed.perturbed_attempt_ends = {2, 5, 7};
  perturbed.perturbed_non_finite_ends = {0, 2, 2};
  perturbed.perturbed_final_success = {1, 0, 1};
  perturbed.perturbed_selection = "successful at some step";
  DemoSet none;
  none.clean = episodes(0, false);
  none.perturbed = episodes(0, true);
  const std::optional<DemoSet> d = demo_prefix(clean, perturbed, 1, 2, 20);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->clean_attempts, 3);
  EXPECT_EQ(d->perturbed_attempts, 5);
  EXPECT_EQ(d->non_finite_episodes, 1 + 2);
  EXPECT_DOUBLE_EQ(d->perturbed_success_rate, 0.5);
  EXPECT_EQ(d->perturbed_selection, "successful at some step");
  EXPECT_EQ(d->clean.episodes, 1);
  EXPECT_EQ(d->perturbed.size(), 2);
  const std::optional<DemoSet> empty = demo_prefix(none, none, 0, 0, 20);
  ASSERT_TRUE(empty.has_value());
  EXPECT_EQ(empty->perturbed_selection, "all");
  EXPECT_EQ(empty->perturbed_attempts, 0);
  EXPECT_EQ(empty->non_finite_episodes, 0);
  // The second clean episode came at attempt 50, past 2 × 20: generating 2 would have stopped.
  EXPECT_FALSE(demo_prefix(clean, none, 2, 0, 20).has_value());
  EXPECT_TRUE(demo_prefix(clean, none, 2, 0, 25).has_value());
  // So would 3 perturbed episodes at 2 attempts each (7 > 6).
  EXPECT_FALSE(demo_prefix(none, perturbed, 0, 3, 2).has_value());
  EXPECT_TRUE(demo_prefix(none, perturbed, 0, 2, 3).has_value());
}

TEST(Demonstrations, BadRequestsAreExplained) {
  try {
    generate_demonstrations(needle_reach(1, 2, "none"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "perturbed episodes need a noise type (--noise)");
  }
  try {
    generate_demonstrations(needle_reach(1, 2, "type3"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "task NeedleReach has no trajectory-level perturbation type 3");
  }
}

// clean × max_attempts_per_episode used to be an int product: 2 × 2^30 wrapped to a negative
// limit, clamped to one attempt, and the second clean episode was refused after a single try.
TEST(Demonstrations, TheAttemptLimitDoesNotOverflow) {
  DemoOptions o = needle_reach(2, 0, "none");
  o.max_attempts_per_episode = 1 << 30;
  const DemoSet d = generate_demonstrations(o);
  EXPECT_EQ(d.clean.episodes, 2);
  EXPECT_GE(d.clean_attempts, 2);
}

TEST(Demonstrations, AbsurdCountsAreRefusedBeforeAnyAllocation) {
  EXPECT_EQ(testing::error_text([] { generate_demonstrations(needle_reach(1, kMaxEpisodes + 1, "gaussian")); }),
            "at most 100000 clean and 100000 perturbed episodes, got 1 and 100001");
  EXPECT_EQ(testing::error_text([] { generate_demonstrations(needle_reach(2147483647, 0, "none")); }),
            "at most 100000 clean and 100000 perturbed episodes, got 2147483647 and 0");
}

}  // namespace
}  // namespace dspbench
