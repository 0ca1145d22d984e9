#include "dsp/thresholds/thresholds.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dsp/thresholds/filter_metrics.hpp"
#include "tests/error_text.hpp"

namespace dspbench::thresholds {
namespace {

std::vector<double> exp_of(const std::vector<double>& logs) {
  std::vector<double> out;
  for (double x : logs) out.push_back(std::exp(x));
  return out;
}

TEST(Thresholds, MeanStrictLooseExactly) {
  const std::vector<double> e = {1, 2, 3, 4, 5};
  // μ̂ = 3, σ̂² = (4 + 1 + 0 + 1 + 4) / (5 − 1) = 2.5
  EXPECT_DOUBLE_EQ(mean_threshold(e), 3.0);
  EXPECT_DOUBLE_EQ(strict_threshold(e), 3.0 - std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(loose_threshold(e), 3.0 + std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(compute_threshold("loose", e), 3.0 + std::sqrt(2.5));
  // The second reading of strict subtracts the variance itself.
  EXPECT_DOUBLE_EQ(strict_variance_threshold(e), 3.0 - 2.5);
  EXPECT_DOUBLE_EQ(compute_threshold("strict_var", e), 0.5);
  // Small, heavy-tailed errors (as δ is in normalised units): μ̂ − σ̂ lies below zero and drops
  // everything, μ̂ − σ̂² stays inside the batch and keeps some.
  const std::vector<double> small = {0.01, 0.01, 0.02, 0.02, 0.03, 0.5};
  EXPECT_LT(strict_threshold(small), 0.0);
  EXPECT_GT(strict_variance_threshold(small), 0.01);
  EXPECT_LT(strict_variance_threshold(small), mean_threshold(small));
}

TEST(Thresholds, OtsuByHand) {
  // log δ = {0, 0, 5, 40, 40}: bins of width 1 → {0, 0, 5, 39, 39}. Cuts at edges 1..5 score
  // 2·3·(0 − 85/3)² ≈ 4817; edges 6..39 all give {0,0,5} | {40,40}: 3·2·(5/3 − 40)² ≈ 8817.
  // The first of the tied best edges is 6.
  const std::vector<double> e = exp_of({0, 0, 5, 40, 40});
  EXPECT_NEAR(std::log(otsu_threshold(e)), 6.0, 1e-9);
}

TEST(Thresholds, KmeansByHand) {
  // log δ = {0,1,2,3,14,16,30}, centres 0 and 30.
  // Round 1: 14 is nearer 0 → {0,1,2,3,14} (mean 4), {16,30} (mean 23).
  // Round 2: 14 is nearer 23 (9 < 10) → {0,1,2,3} (1.5), {14,16,30} (20). Stable.
  // Midpoint (1.5 + 20) / 2 = 10.75.
  const std::vector<double> e = exp_of({0, 1, 2, 3, 14, 16, 30});
  EXPECT_NEAR(std::log(kmeans_threshold(e)), 10.75, 1e-9);
}

TEST(Thresholds, GmmSymmetricClustersCutAtCentre) {
  // Mirror-image clusters in log space: equal weights and variances, so the equal-posterior
  // point is the midpoint 0, i.e. δ = 1.
  const std::vector<double> e = exp_of({-5.1, -5.0, -4.9, 4.9, 5.0, 5.1});
  EXPECT_NEAR(gmm_threshold(e), 1.0, 1e-6);
}

TEST(Thresholds, GmmUnequalWeightsShiftTowardsMinority) {
  // Eight low values, two high: the weights differ, yet the cut must stay between the clusters.
  const std::vector<double> e =
      exp_of({-5.2, -5.1, -5.0, -5.0, -4.9, -4.8, -5.05, -4.95, 4.9, 5.1});
  const double cut = std::log(gmm_threshold(e));
  EXPECT_GT(cut, -4.8);
  EXPECT_LT(cut, 4.9);
}

struct Bimodal {
  std::vector<double> errors;
  std::vector<bool> perturbed;
};

Bimodal bimodal_sample() {
  Rng rng(2024);
  Bimodal b;
  for (int i = 0; i < 900; ++i) {
    b.errors.push_back(1e-3 * std::exp(rng.normal(0.0, 0.5)));
    b.perturbed.push_back(false);
  }
  for (int i = 0; i < 100; ++i) {
    b.errors.push_back(1e-1 * std::exp(rng.normal(0.0, 0.5)));
    b.perturbed.push_back(true);
  }
  return b;
}

TEST(Thresholds, AdaptiveMethodsSeparateBimodalLogNormal) {
  const Bimodal b = bimodal_sample();
  for (const char* name : {"otsu", "gmm", "kmeans", "mean"}) {
    const double cut = compute_threshold(name, b.errors);
    std::printf("bimodal %-6s threshold %.3g\n", name, cut);
    EXPECT_GT(cut, 3e-3) << name;
    EXPECT_LT(cut, 3e-2) << name;
    const FilterCounts c = count_filter(b.errors, cut, b.perturbed);
    EXPECT_GE(*c.recall(), 0.97) << name;
    EXPECT_GE(*c.precision(), 0.97) << name;
  }
}

TEST(Thresholds, DegenerateInputs) {
  for (const ThresholdEntry& entry : threshold_registry()) {
    const std::string name(entry.name);
    EXPECT_DOUBLE_EQ(compute_threshold(name, std::vector<double>{0.25}), 0.25) << name;
    const std::vector<double> same = {0.1, 0.1, 0.1, 0.1};
    const double cut = compute_threshold(name, same);
    EXPECT_DOUBLE_EQ(cut, 0.1) << name;
    EXPECT_TRUE(keeps(0.1, cut)) << name;
    const std::string empty = testing::error_text([&] { compute_threshold(name, std::vector<double>{}); });
    EXPECT_NE(empty.find("needs at least one error value"), std::string::npos) << empty;
    // Two distinct values give a finite cut that keeps the smaller one.
    const double two = compute_threshold(name, std::vector<double>{1e-4, 1e-2});
    EXPECT_TRUE(std::isfinite(two)) << name;
    if (name != "strict") {
      EXPECT_TRUE(keeps(1e-4, two)) << name;
    }
  }
}

TEST(Thresholds, MostlyEqualBatchStillSplits) {
  // p10 == p90 here; GMM falls back to min/max initial means.
  std::vector<double> e(20, 1e-3);
  e.push_back(1.0);
  for (const char* name : {"otsu", "gmm", "kmeans"}) {
    const double cut = compute_threshold(name, e);
    EXPECT_TRUE(keeps(1e-3, cut)) << name;
    EXPECT_FALSE(keeps(1.0, cut)) << name;
  }
}

TEST(Thresholds, LogSpaceRejectsNonPositive) {
  const std::vector<double> e = {0.1, 0.0, 0.3};
  const std::string text = testing::error_text([&] { compute_threshold("otsu", e); });
  EXPECT_NE(text.find("threshold 'otsu' works on log(error)"), std::string::npos) << text;
  EXPECT_NE(text.find("error #1 is 0"), std::string::npos) << text;
  EXPECT_THROW(gmm_threshold(std::vector<double>{-1.0, 1.0}), Error);
  EXPECT_THROW(kmeans_threshold(std::vector<double>{1.0, INFINITY}), Error);
  // The moment-based thresholds accept zeros.
  EXPECT_NEAR(compute_threshold("mean", e), 0.4 / 3.0, 1e-15);
}

TEST(Thresholds, UnknownNameSuggestsNearest) {
  const std::string text = testing::error_text([] { find_threshold("otsuu"); });
  EXPECT_NE(text.find("unknown threshold 'otsuu'"), std::string::npos) << text;
  EXPECT_NE(text.find("did you mean 'otsu'"), std::string::npos) << text;
  EXPECT_NE(text.find("kmeans"), std::string::npos) << text;
  const std::string other = testing::error_text([] { compute_threshold("k-means", std::vector<double>{1}); });
  EXPECT_NE(other.find("did you mean 'kmeans'"), std::string::npos) << other;
}

TEST(Thresholds, RegistryListsThePapersSixAndStrictsSecondReading) {
  const std::vector<std::string> names = threshold_names();
  const std::vector<std::string> expected = {"mean", "strict", "strict_var", "loose", "otsu", "gmm", "kmeans"};
  EXPECT_EQ(names, expected);
  for (const ThresholdEntry& e : threshold_registry()) EXPECT_FALSE(e.description.empty());
}

TEST(FilterMetrics, CountsAndRatios) {
  FilterCounts c;
  // dropped, perturbed
  c.add_batch({true, true, false, false, true}, {true, false, true, false, true});
  // perturbed dropped 2, clean dropped 1, perturbed kept 1, clean kept 1
  EXPECT_EQ(c.perturbed_dropped, 2u);
  EXPECT_EQ(c.clean_dropped, 1u);
  EXPECT_EQ(c.perturbed_kept, 1u);
  EXPECT_EQ(c.clean_kept, 1u);
  EXPECT_DOUBLE_EQ(*c.recall(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*c.precision(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*c.accuracy(), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(*c.kept_fraction(), 2.0 / 5.0);

  // Accumulating a second batch equals counting both at once.
  FilterCounts second = count_filter(std::vector<double>{0.1, 0.9}, 0.5, {false, true});
  c += second;
  EXPECT_EQ(c.total(), 7u);
  EXPECT_DOUBLE_EQ(*c.recall(), 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(*c.accuracy(), 5.0 / 7.0);
}

TEST(FilterMetrics, UndefinedRatiosAreEmpty) {
  FilterCounts c;
  EXPECT_FALSE(c.accuracy().has_value());
  c.add(false, false);
  EXPECT_FALSE(c.recall().has_value());     // no perturbed sample seen
  EXPECT_FALSE(c.precision().has_value());  // nothing dropped
  EXPECT_DOUBLE_EQ(*c.kept_fraction(), 1.0);
  EXPECT_THROW(c.add_batch({true}, {true, false}), Error);
}

TEST(FilterMetrics, KeepRuleIsLessOrEqual) {
  const FilterCounts c = count_filter(std::vector<double>{0.5, 0.5000001}, 0.5, {false, true});
  EXPECT_EQ(c.clean_kept, 1u);
  EXPECT_EQ(c.perturbed_dropped, 1u);
}

}  // namespace
}  // namespace dspbench::thresholds
