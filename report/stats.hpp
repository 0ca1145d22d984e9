// Aggregate statistics and stratified-bootstrap confidence intervals, following rliable
// (Agarwal et al., "Deep Reinforcement Learning at the Edge of the Statistical Precipice",
// NeurIPS 2021; github.com/google-research/rliable): the aggregates (IQM, mean, median, optimality
// gap, probability of improvement) of its rliable/metrics.py, the bootstraps (StratifiedBootstrap,
// StratifiedIndependentBootstrap, get_interval_estimates) of its rliable/library.py.
//
// Layout: a ScoreMatrix holds one algorithm's scores, runs × tasks. Every task has the same
// number of runs, because the stratified bootstrap resamples runs within each task and
// rliable's aggregates assume a rectangular array.
//
// Differences from rliable that matter when comparing numbers:
//  - replicates come from dspbench::Rng, so CIs match Python statistically, not bit for bit
//    (rliable's own draws use NumPy's global RNG and are not reproducible either);
//  - only the percentile interval method is provided (rliable's default).
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/rng.hpp"

namespace dspbench::report {

class ScoreMatrix {
 public:
  ScoreMatrix() = default;
  ScoreMatrix(std::size_t runs, std::size_t tasks, double fill = 0.0);

  // rows[r][t] = score of run r on task t (the rliable array layout).
  static ScoreMatrix from_rows(const std::vector<std::vector<double>>& rows);
  // columns[t][r] = score of run r on task t; the natural layout when results arrive per task.
  // `task_names` (optional, same length as columns) only improves the error message.
  static ScoreMatrix from_task_columns(const std::vector<std::vector<double>>& columns,
                                       const std::vector<std::string>& task_names = {});

  std::size_t runs() const { return runs_; }
  std::size_t tasks() const { return tasks_; }
  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }

  double operator()(std::size_t run, std::size_t task) const { return values_[task * runs_ + run]; }
  double& operator()(std::size_t run, std::size_t task) { return values_[task * runs_ + run]; }

  // Stored task by task, so a task's runs are contiguous: resampling and per-task means
  // then walk memory linearly.
  std::span<const double> task(std::size_t t) const {
    return {values_.data() + t * runs_, runs_};
  }
  std::span<double> task(std::size_t t) { return {values_.data() + t * runs_, runs_}; }
  // All runs × tasks entries, task-major.
  std::span<const double> values() const { return values_; }

 private:
  std::size_t runs_ = 0;
  std::size_t tasks_ = 0;
  std::vector<double> values_;
};

// ---- Aggregates (each demands a non-empty matrix) ---------------------------------------

// Interquartile mean over ALL pooled entries: scipy trim_mean(·, 0.25, axis=None), i.e. drop
// floor(n/4) entries at each end and average the rest (no fractional trimming).
double iqm(const ScoreMatrix& scores);
// Mean over tasks of the per-task mean over runs.
double mean(const ScoreMatrix& scores);
// Median over tasks of the per-task mean over runs.
double median(const ScoreMatrix& scores);
// gamma − mean over all entries of min(score, gamma).
double optimality_gap(const ScoreMatrix& scores, double gamma = 1.0);
// Mean over tasks of the Mann-Whitney U / (n_x·n_y) for "x > y" (ties count half); a task whose
// two columns are identical contributes 0.5. X and Y need the same task count, not run count.
double probability_of_improvement(const ScoreMatrix& x, const ScoreMatrix& y);

// Trimmed mean of a plain sample with scipy's rule (cut = floor(proportion·n) per side).
// Reorders `values` (partial selection, no full sort).
double trimmed_mean(std::span<double> values, double proportion);

// NumPy's default percentile: q in [0, 1], position q·(n−1), linear interpolation between the
// neighbouring order statistics. Reorders `values`.
double percentile_linear(std::span<double> values, double q);

// Score distribution (performance profile): fraction of all entries strictly greater than
// each tau.
std::vector<double> score_distribution(const ScoreMatrix& scores, const std::vector<double>& taus);

// ---- Bootstrap --------------------------------------------------------------------------

struct IntervalEstimate {
  double point = 0.0;  // the statistic on the original scores (not the bootstrap mean)
  double low = 0.0;
  double high = 0.0;
  double width() const { return high - low; }
};

using Statistic = std::function<double(const ScoreMatrix&)>;
using MultiStatistic = std::function<std::vector<double>(const ScoreMatrix&)>;
using PairStatistic = std::function<double(const ScoreMatrix&, const ScoreMatrix&)>;

// Stratified bootstrap (rliable default, task_bootstrap=False): every replicate redraws, with
// replacement and independently for every task, `runs` run indices within that task.
// Percentile interval at `confidence` (two-sided). Deterministic for a given Rng state.
IntervalEstimate bootstrap_ci(const ScoreMatrix& scores, const Statistic& statistic, Rng& rng,
                              std::size_t reps = 50000, double confidence = 0.95);

// Several statistics on the same replicates (one shared resampling, as rliable does for a
// function returning K values). Result k belongs to statistic output k.
std::vector<IntervalEstimate> bootstrap_ci_multi(const ScoreMatrix& scores,
                                                 const MultiStatistic& statistic, Rng& rng,
                                                 std::size_t reps = 50000,
                                                 double confidence = 0.95);

// Two score sets resampled independently (rliable's StratifiedIndependentBootstrap): each
// set's runs are redrawn within each task on its own; the sets may differ in run count but
// must have the same tasks.
IntervalEstimate bootstrap_ci_pair(const ScoreMatrix& x, const ScoreMatrix& y,
                                   const PairStatistic& statistic, Rng& rng,
                                   std::size_t reps = 2000, double confidence = 0.95);

// CI for P(X > Y) — rliable's README uses 2000 replicates for this.
IntervalEstimate probability_of_improvement_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                               Rng& rng, std::size_t reps = 2000,
                                               double confidence = 0.95);

// CI for statistic(X) − statistic(Y) under independent resampling of both sets; an interval
// that excludes 0 says the difference is not explained by run-to-run noise.
IntervalEstimate bootstrap_difference_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                         const Statistic& statistic, Rng& rng,
                                         std::size_t reps = 50000, double confidence = 0.95);

// ---- Two-sample test ------------------------------------------------------------------

// One-sided permutation test of mean(a) − mean(b) > 0: p is the share of the C(n_a + n_b, n_a)
// ways to split the pooled runs into sides of n_a and n_b whose difference of means is at least
// the observed one. Exact (every split) up to kMaxExactSplits splits, else `monte_carlo` random
// splits from `rng` (p = (1 + b) / (1 + draws)). Under "both sides come from one distribution"
// P(p ≤ α) ≤ α, so "p ≤ α" is a decision rule with a false-alarm rate of at most α; with 3 runs a
// side the smallest p there is is 1/20.
struct PermutationTest {
  double difference = 0;  // mean(a) − mean(b)
  double p = 1;
  double min_p = 1;       // the smallest p these sample sizes can give (1 / splits, exact)
  double splits = 0;      // C(n_a + n_b, n_a)
  bool exact = true;
};
inline constexpr double kMaxExactSplits = 2e6;
PermutationTest permutation_test_greater(const std::vector<double>& a, const std::vector<double>& b, Rng& rng,
                                         std::size_t monte_carlo = 200000);

struct ProfilePoint {
  double tau = 0.0;
  IntervalEstimate fraction;  // fraction of entries with score > tau
};

// Performance profile with percentile CIs from the stratified bootstrap (rliable default
// reps = 2000).
std::vector<ProfilePoint> performance_profile(const ScoreMatrix& scores,
                                              const std::vector<double>& taus, Rng& rng,
                                              std::size_t reps = 2000, double confidence = 0.95);

}  // namespace dspbench::report
