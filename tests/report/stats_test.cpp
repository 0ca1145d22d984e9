#include "report/stats.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <vector>

#include "core/error.hpp"

namespace dspbench::report {
namespace {

// rliable tests/rliable/metrics_test.py: rows are runs, columns are tasks.
ScoreMatrix rliable_x() { return ScoreMatrix::from_rows({{1, 2}, {2, 2}, {1, 1}, {2, 1}}); }
ScoreMatrix rliable_y() { return ScoreMatrix::from_rows({{1, 1}, {2, 2}, {3, 3}}); }

ScoreMatrix random_scores(std::size_t runs, std::size_t tasks, Rng& rng) {
  ScoreMatrix m(runs, tasks);
  for (std::size_t t = 0; t < tasks; ++t)
    for (std::size_t r = 0; r < runs; ++r) m(r, t) = rng.normal(0.5 + 0.03 * t, 0.15);
  return m;
}

TEST(StatsAggregates, RliableTestVectors) {
  const ScoreMatrix x = rliable_x();
  EXPECT_DOUBLE_EQ(median(x), 1.5);
  EXPECT_DOUBLE_EQ(mean(x), 1.5);
  EXPECT_DOUBLE_EQ(iqm(x), 1.5);
  const ScoreMatrix y = rliable_y();
  EXPECT_DOUBLE_EQ(median(y), 2.0);
  EXPECT_DOUBLE_EQ(mean(y), 2.0);
  EXPECT_DOUBLE_EQ(iqm(y), 2.0);
  EXPECT_NEAR(probability_of_improvement(x, y), 1.0 / 3.0, 1e-15);
}

TEST(StatsAggregates, IdenticalColumnsGiveOneHalf) {
  const ScoreMatrix x = rliable_x();
  EXPECT_DOUBLE_EQ(probability_of_improvement(x, x), 0.5);
}

TEST(StatsAggregates, ProbabilityOfImprovementDominance) {
  const ScoreMatrix lo = ScoreMatrix::from_rows({{0.1, 0.2}, {0.3, 0.1}});
  const ScoreMatrix hi = ScoreMatrix::from_rows({{0.9, 0.8}, {0.7, 0.95}, {0.8, 0.9}});
  EXPECT_DOUBLE_EQ(probability_of_improvement(hi, lo), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement(lo, hi), 0.0);
}

TEST(StatsAggregates, TrimmingRuleFiveEntries) {
  // n = 5 → floor(1.25) = 1 per side → mean of the middle three {2, 3, 4}.
  const ScoreMatrix m = ScoreMatrix::from_rows({{100.0, 2.0, 3.0, -50.0, 4.0}});
  EXPECT_DOUBLE_EQ(iqm(m), 3.0);
}

TEST(StatsAggregates, TrimmingRuleTenEntries) {
  // n = 10 → floor(2.5) = 2 per side → mean of ranks 2..7 of 1..10 = (3+4+5+6+7+8)/6 = 5.5.
  const ScoreMatrix m = ScoreMatrix::from_rows({{10, 1, 9, 2, 8}, {3, 7, 4, 6, 5}});
  EXPECT_DOUBLE_EQ(iqm(m), 5.5);
  // Replacing the extremes changes nothing, since whole entries are trimmed.
  const ScoreMatrix outliers = ScoreMatrix::from_rows({{1e9, -1e9, 9, 2, 8}, {3, 7, 4, 6, 5}});
  EXPECT_DOUBLE_EQ(iqm(outliers), 5.5);
}

TEST(StatsAggregates, SmallSampleIqmIsPlainMean) {
  const ScoreMatrix m = ScoreMatrix::from_rows({{1.0, 2.0, 6.0}});
  EXPECT_DOUBLE_EQ(iqm(m), 3.0);
}

TEST(StatsAggregates, MedianOfTaskMeans) {
  // Task means 1, 5, 3 → median 3; with a fourth task mean 4 → (3 + 4) / 2.
  EXPECT_DOUBLE_EQ(median(ScoreMatrix::from_rows({{0, 4, 2}, {2, 6, 4}})), 3.0);
  EXPECT_DOUBLE_EQ(median(ScoreMatrix::from_rows({{0, 4, 2, 4}, {2, 6, 4, 4}})), 3.5);
}

TEST(StatsAggregates, OptimalityGap) {
  const ScoreMatrix m = ScoreMatrix::from_rows({{0.5, 1.5}, {0.0, 1.0}});
  // min(·, 1) = {0.5, 1, 0, 1} → mean 0.625 → gap 0.375.
  EXPECT_DOUBLE_EQ(optimality_gap(m), 0.375);
  EXPECT_DOUBLE_EQ(optimality_gap(m, 2.0), 2.0 - 0.75);
}

TEST(StatsAggregates, ScoreDistributionIsStrict) {
  const ScoreMatrix m = ScoreMatrix::from_rows({{0.0, 0.5}, {0.5, 1.0}});
  const std::vector<double> f = score_distribution(m, {-1.0, 0.0, 0.5, 1.0});
  ASSERT_EQ(f.size(), 4u);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_DOUBLE_EQ(f[1], 0.75);
  EXPECT_DOUBLE_EQ(f[2], 0.25);
  EXPECT_DOUBLE_EQ(f[3], 0.0);
}

TEST(StatsPercentile, NumpyLinearInterpolation) {
  // np.percentile([1, 2, 3, 4], [0, 25, 50, 75, 100]) = [1, 1.75, 2.5, 3.25, 4]
  const std::vector<double> base = {4, 1, 3, 2};
  const double qs[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  const double expected[] = {1.0, 1.75, 2.5, 3.25, 4.0};
  for (int i = 0; i < 5; ++i) {
    std::vector<double> v = base;
    EXPECT_DOUBLE_EQ(percentile_linear(v, qs[i]), expected[i]) << "q=" << qs[i];
  }
  // np.percentile([10, 20, 30, 40, 50], 2.5) = 10 + 0.1·10 = 11; 97.5 → 49.
  std::vector<double> v = {50, 10, 40, 20, 30};
  EXPECT_DOUBLE_EQ(percentile_linear(v, 0.025), 11.0);
  EXPECT_DOUBLE_EQ(percentile_linear(v, 0.975), 49.0);
}

TEST(StatsScoreMatrix, UnequalRunsPerTaskIsAnError) {
  try {
    ScoreMatrix::from_task_columns({{1, 2, 3}, {1, 2}}, {"NeedlePick", "BiPegTransfer"});
    FAIL() << "expected dspbench::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("same number of runs"), std::string::npos) << what;
    EXPECT_NE(what.find("task 'BiPegTransfer' has 2 runs"), std::string::npos) << what;
    EXPECT_NE(what.find("task 'NeedlePick' has 3"), std::string::npos) << what;
  }
  EXPECT_THROW(ScoreMatrix::from_rows({{1, 2}, {3}}), Error);
}

TEST(StatsScoreMatrix, EmptyMatrixIsAnError) {
  EXPECT_THROW(iqm(ScoreMatrix()), Error);
}

TEST(StatsBootstrap, ContainsPointEstimate) {
  Rng data_rng(7);
  const ScoreMatrix s = random_scores(5, 10, data_rng);
  Rng rng(1);
  for (const Statistic& stat : {Statistic(iqm), Statistic(mean), Statistic(median)}) {
    const IntervalEstimate ci = bootstrap_ci(s, stat, rng, 5000);
    EXPECT_LE(ci.low, ci.point);
    EXPECT_GE(ci.high, ci.point);
    EXPECT_GT(ci.width(), 0.0);
  }
}

TEST(StatsBootstrap, ShrinksWithMoreRuns) {
  Rng data_rng(11);
  const ScoreMatrix few = random_scores(5, 6, data_rng);
  const ScoreMatrix many = random_scores(80, 6, data_rng);
  Rng rng(3);
  const IntervalEstimate wide = bootstrap_ci(few, iqm, rng, 4000);
  const IntervalEstimate narrow = bootstrap_ci(many, iqm, rng, 4000);
  EXPECT_LT(narrow.width(), 0.5 * wide.width());
}

TEST(StatsBootstrap, ConstantMatrixHasZeroWidth) {
  const ScoreMatrix s(4, 3, 0.7);
  Rng rng(5);
  const IntervalEstimate ci = bootstrap_ci(s, iqm, rng, 1000);
  EXPECT_DOUBLE_EQ(ci.point, 0.7);
  EXPECT_DOUBLE_EQ(ci.low, 0.7);
  EXPECT_DOUBLE_EQ(ci.high, 0.7);
}

TEST(StatsBootstrap, SameSeedSameInterval) {
  Rng data_rng(2);
  const ScoreMatrix s = random_scores(5, 4, data_rng);
  Rng a(42), b(42), c(43);
  const IntervalEstimate ia = bootstrap_ci(s, mean, a, 2000);
  const IntervalEstimate ib = bootstrap_ci(s, mean, b, 2000);
  const IntervalEstimate ic = bootstrap_ci(s, mean, c, 2000);
  EXPECT_EQ(ia.low, ib.low);
  EXPECT_EQ(ia.high, ib.high);
  EXPECT_TRUE(ia.low != ic.low || ia.high != ic.high);
}

TEST(StatsBootstrap, ResamplingStaysWithinTask) {
  // Task 0 holds only 0s and 1s, task 1 only 10s: if runs leaked across tasks the mean of
  // task 1 would move.
  const ScoreMatrix s = ScoreMatrix::from_rows({{0, 10}, {1, 10}, {0, 10}});
  Rng rng(9);
  const IntervalEstimate ci = bootstrap_ci(
      s, [](const ScoreMatrix& m) { return m(0, 1) + m(1, 1) + m(2, 1); }, rng, 500);
  EXPECT_DOUBLE_EQ(ci.low, 30.0);
  EXPECT_DOUBLE_EQ(ci.high, 30.0);
}

TEST(StatsBootstrap, ConfidenceIsValidated) {
  Rng rng(1);
  EXPECT_THROW(bootstrap_ci(rliable_x(), iqm, rng, 10, 1.5), Error);
  EXPECT_THROW(bootstrap_ci(rliable_x(), iqm, rng, 0), Error);
}

TEST(StatsBootstrap, MultiSharesReplicates) {
  Rng data_rng(4);
  const ScoreMatrix s = random_scores(5, 5, data_rng);
  Rng a(8), b(8);
  const std::vector<IntervalEstimate> both = bootstrap_ci_multi(
      s, [](const ScoreMatrix& m) { return std::vector<double>{iqm(m), mean(m)}; }, a, 2000);
  const IntervalEstimate alone = bootstrap_ci(s, iqm, b, 2000);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].low, alone.low);
  EXPECT_EQ(both[0].high, alone.high);
  EXPECT_DOUBLE_EQ(both[1].point, mean(s));
}

TEST(StatsBootstrap, ProbabilityOfImprovementInterval) {
  Rng data_rng(6);
  ScoreMatrix better = random_scores(5, 4, data_rng);
  const ScoreMatrix worse = random_scores(7, 4, data_rng);
  for (double& v : better.task(0)) v += 0.5;
  for (double& v : better.task(1)) v += 0.5;
  for (double& v : better.task(2)) v += 0.5;
  for (double& v : better.task(3)) v += 0.5;
  Rng rng(10);
  const IntervalEstimate ci = probability_of_improvement_ci(better, worse, rng);
  EXPECT_DOUBLE_EQ(ci.point, probability_of_improvement(better, worse));
  EXPECT_GT(ci.low, 0.5);
  EXPECT_LE(ci.high, 1.0);
  EXPECT_LE(ci.low, ci.point);
  EXPECT_GE(ci.high, ci.point);
}

TEST(StatsBootstrap, DifferenceInterval) {
  Rng data_rng(12);
  const ScoreMatrix a = random_scores(10, 5, data_rng);
  ScoreMatrix shifted = a;
  for (std::size_t t = 0; t < shifted.tasks(); ++t)
    for (double& v : shifted.task(t)) v += 1.0;
  Rng rng(13);
  const IntervalEstimate d = bootstrap_difference_ci(shifted, a, iqm, rng, 2000);
  EXPECT_NEAR(d.point, 1.0, 1e-12);
  EXPECT_GT(d.low, 0.8);
  EXPECT_LT(d.high, 1.2);
  // Same data on both sides: the interval straddles zero.
  const IntervalEstimate same = bootstrap_difference_ci(a, a, iqm, rng, 2000);
  EXPECT_DOUBLE_EQ(same.point, 0.0);
  EXPECT_LT(same.low, 0.0);
  EXPECT_GT(same.high, 0.0);
  EXPECT_THROW(bootstrap_difference_ci(a, ScoreMatrix(3, 2, 0.0), iqm, rng, 10), Error);
}

TEST(StatsBootstrap, PerformanceProfile) {
  Rng data_rng(14);
  const ScoreMatrix s = random_scores(5, 10, data_rng);
  const std::vector<double> taus = {-10.0, 0.5, 10.0};
  Rng rng(15);
  const std::vector<ProfilePoint> profile = performance_profile(s, taus, rng);
  ASSERT_EQ(profile.size(), 3u);
  EXPECT_DOUBLE_EQ(profile[0].tau, -10.0);
  EXPECT_DOUBLE_EQ(profile[0].fraction.point, 1.0);
  EXPECT_DOUBLE_EQ(profile[0].fraction.low, 1.0);
  EXPECT_DOUBLE_EQ(profile[2].fraction.high, 0.0);
  EXPECT_LT(profile[1].fraction.low, profile[1].fraction.point);
  EXPECT_GT(profile[1].fraction.high, profile[1].fraction.point);
}

// The exact permutation test of the verdicts: 3 runs a side have 20 splits, so p moves in steps
// of 1/20 and cannot go below it; the observed split counts itself.
TEST(StatsPermutation, ThreeAgainstThreeHasTwentySplits) {
  Rng rng(1);
  const PermutationTest all_above = permutation_test_greater({0.9, 0.8, 0.7}, {0.1, 0.2, 0.3}, rng);
  EXPECT_TRUE(all_above.exact);
  EXPECT_DOUBLE_EQ(all_above.splits, 20);
  EXPECT_DOUBLE_EQ(all_above.min_p, 0.05);
  EXPECT_DOUBLE_EQ(all_above.p, 0.05);
  EXPECT_NEAR(all_above.difference, 0.6, 1e-12);
  // The reference set's BiPegTransfer: DSP 0.90, 0.58, 0.64 against Perturbed 0.62, 0.48, 0.62
  // (reference/README.md): 4 of the 20 splits reach +0.14.
  const PermutationTest bipsm = permutation_test_greater({0.90, 0.58, 0.64}, {0.62, 0.48, 0.62}, rng);
  EXPECT_DOUBLE_EQ(bipsm.p, 4.0 / 20.0);
  // Below: every split is at least as large as the observed smallest one.
  EXPECT_DOUBLE_EQ(permutation_test_greater({0.1, 0.2, 0.3}, {0.9, 0.8, 0.7}, rng).p, 1.0);
  // Unequal sides: C(7, 2) = 21 splits.
  EXPECT_DOUBLE_EQ(permutation_test_greater({1, 1}, {0, 0, 0, 0, 0}, rng).p, 1.0 / 21.0);
  EXPECT_THROW(permutation_test_greater({}, {1.0}, rng), Error);
}

// Beyond 2e6 splits the test draws random splits instead, and says so.
TEST(StatsPermutation, LargeSamplesFallBackToMonteCarlo) {
  std::vector<double> a(15), b(15);
  for (int i = 0; i < 15; ++i) a[i] = 0.5 + 0.01 * i, b[i] = 0.3 + 0.01 * i;
  Rng rng(2);
  const PermutationTest t = permutation_test_greater(a, b, rng, 20000);
  EXPECT_FALSE(t.exact);
  EXPECT_GT(t.splits, kMaxExactSplits);
  EXPECT_LT(t.p, 0.001);
  EXPECT_GE(t.p, 1.0 / 20001.0);
}

TEST(StatsBootstrap, FiftyThousandIqmReplicatesAreFast) {
  Rng data_rng(16);
  const ScoreMatrix s = random_scores(5, 10, data_rng);
  Rng rng(17);
  const auto start = std::chrono::steady_clock::now();
  const IntervalEstimate ci = bootstrap_ci(s, iqm, rng, 50000);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("bootstrap_seconds", std::to_string(seconds));
  std::printf("50k IQM replicates on 5x10: %.3f s\n", seconds);
  EXPECT_LT(ci.low, ci.high);
  // Generous so a loaded or debug machine does not flake; Release is ~100x below this.
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
}  // namespace dspbench::report
