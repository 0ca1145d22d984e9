#include "report/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace dspbench::report {

ScoreMatrix::ScoreMatrix(std::size_t runs, std::size_t tasks, double fill)
    : runs_(runs), tasks_(tasks), values_(runs * tasks, fill) {}

ScoreMatrix ScoreMatrix::from_rows(const std::vector<std::vector<double>>& rows) {
  if (rows.empty()) return ScoreMatrix();
  const std::size_t tasks = rows.front().size();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    DSP_DEMAND(rows[r].size() == tasks,
               "score matrix: run " << r << " has " << rows[r].size() << " task scores but run 0 has "
                                    << tasks << "; every run must report every task");
  }
  ScoreMatrix m(rows.size(), tasks);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t t = 0; t < tasks; ++t) m(r, t) = rows[r][t];
  return m;
}

ScoreMatrix ScoreMatrix::from_task_columns(const std::vector<std::vector<double>>& columns,
                                           const std::vector<std::string>& task_names) {
  if (columns.empty()) return ScoreMatrix();
  auto label = [&](std::size_t t) {
    return t < task_names.size() ? "task '" + task_names[t] + "'" : "task " + std::to_string(t);
  };
  const std::size_t runs = columns.front().size();
  for (std::size_t t = 0; t < columns.size(); ++t) {
    DSP_DEMAND(columns[t].size() == runs,
               "score matrix: all tasks must have the same number of runs, but "
                   << label(t) << " has " << columns[t].size() << " runs and " << label(0) << " has "
                   << runs << " (the stratified bootstrap resamples runs within each task)");
  }
  ScoreMatrix m(runs, columns.size());
  for (std::size_t t = 0; t < columns.size(); ++t)
    std::copy(columns[t].begin(), columns[t].end(), m.task(t).begin());
  return m;
}

namespace {

void demand_non_empty(const ScoreMatrix& s, const char* what) {
  DSP_DEMAND(!s.empty(), what << ": the score matrix is empty (need at least one run and one task)");
}

// Bootstrap replicates call the aggregates tens of thousands of times; reusing one buffer per
// thread keeps them allocation-free.
std::vector<double>& scratch_buffer() {
  thread_local std::vector<double> buffer;
  return buffer;
}

double task_mean(std::span<const double> runs) {
  return std::accumulate(runs.begin(), runs.end(), 0.0) / static_cast<double>(runs.size());
}

void demand_confidence(double confidence, std::size_t reps) {
  DSP_DEMAND(confidence > 0.0 && confidence < 1.0,
             "bootstrap: confidence must lie strictly between 0 and 1, got " << confidence);
  DSP_DEMAND(reps > 0, "bootstrap: the number of replicates must be positive");
}

// One stratified replicate: within every task, redraw `runs` runs with replacement.
void resample_into(const ScoreMatrix& source, ScoreMatrix& target, Rng& rng) {
  const std::size_t runs = source.runs();
  for (std::size_t t = 0; t < source.tasks(); ++t) {
    std::span<const double> from = source.task(t);
    std::span<double> to = target.task(t);
    for (std::size_t r = 0; r < runs; ++r) to[r] = from[rng.below(runs)];
  }
}

IntervalEstimate interval_from(double point, std::vector<double>& replicates, double confidence) {
  const double alpha = (1.0 - confidence) / 2.0;
  IntervalEstimate e;
  e.point = point;
  e.low = percentile_linear(replicates, alpha);
  e.high = percentile_linear(replicates, 1.0 - alpha);
  return e;
}

}  // namespace

double trimmed_mean(std::span<double> values, double proportion) {
  DSP_DEMAND(!values.empty(), "trimmed mean of an empty sample");
  DSP_DEMAND(proportion >= 0.0 && proportion < 0.5,
             "trimmed mean: proportion must be in [0, 0.5), got " << proportion);
  const std::size_t n = values.size();
  const auto cut = static_cast<std::size_t>(std::floor(proportion * static_cast<double>(n)));
  auto first = values.begin() + static_cast<std::ptrdiff_t>(cut);
  auto last = values.end() - static_cast<std::ptrdiff_t>(cut);
  if (cut > 0) {
    // Two selections isolate the middle block without sorting it.
    std::nth_element(values.begin(), first, values.end());
    std::nth_element(first, last, values.end());
  }
  return std::accumulate(first, last, 0.0) / static_cast<double>(n - 2 * cut);
}

double percentile_linear(std::span<double> values, double q) {
  DSP_DEMAND(!values.empty(), "percentile of an empty sample");
  DSP_DEMAND(q >= 0.0 && q <= 1.0, "percentile: q must be in [0, 1], got " << q);
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const double fraction = position - static_cast<double>(below);
  auto nth = values.begin() + static_cast<std::ptrdiff_t>(below);
  std::nth_element(values.begin(), nth, values.end());
  const double lower = *nth;
  if (fraction == 0.0 || below + 1 >= values.size()) return lower;
  // After the selection, the next order statistic is the smallest value to the right.
  const double upper = *std::min_element(nth + 1, values.end());
  return lower + fraction * (upper - lower);
}

double iqm(const ScoreMatrix& scores) {
  demand_non_empty(scores, "IQM");
  std::vector<double>& buffer = scratch_buffer();
  buffer.assign(scores.values().begin(), scores.values().end());
  return trimmed_mean(buffer, 0.25);
}

double mean(const ScoreMatrix& scores) {
  demand_non_empty(scores, "mean");
  double sum = 0.0;
  for (std::size_t t = 0; t < scores.tasks(); ++t) sum += task_mean(scores.task(t));
  return sum / static_cast<double>(scores.tasks());
}

double median(const ScoreMatrix& scores) {
  demand_non_empty(scores, "median");
  std::vector<double>& buffer = scratch_buffer();
  buffer.resize(scores.tasks());
  for (std::size_t t = 0; t < scores.tasks(); ++t) buffer[t] = task_mean(scores.task(t));
  return percentile_linear(buffer, 0.5);
}

double optimality_gap(const ScoreMatrix& scores, double gamma) {
  demand_non_empty(scores, "optimality gap");
  double sum = 0.0;
  for (double v : scores.values()) sum += std::min(v, gamma);
  return gamma - sum / static_cast<double>(scores.size());
}

double probability_of_improvement(const ScoreMatrix& x, const ScoreMatrix& y) {
  demand_non_empty(x, "probability of improvement (X)");
  demand_non_empty(y, "probability of improvement (Y)");
  DSP_DEMAND(x.tasks() == y.tasks(), "probability of improvement: X has "
                                         << x.tasks() << " tasks but Y has " << y.tasks()
                                         << "; both must score the same tasks");
  double sum = 0.0;
  for (std::size_t t = 0; t < x.tasks(); ++t) {
    std::span<const double> xs = x.task(t);
    std::span<const double> ys = y.task(t);
    if (xs.size() == ys.size() && std::equal(xs.begin(), xs.end(), ys.begin())) {
      sum += 0.5;
      continue;
    }
    // Run counts are small (a handful of seeds), so the direct pair count is cheapest.
    double u = 0.0;
    for (double a : xs)
      for (double b : ys) u += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
    sum += u / static_cast<double>(xs.size() * ys.size());
  }
  return sum / static_cast<double>(x.tasks());
}

std::vector<double> score_distribution(const ScoreMatrix& scores, const std::vector<double>& taus) {
  demand_non_empty(scores, "score distribution");
  std::vector<double> fractions(taus.size(), 0.0);
  for (std::size_t i = 0; i < taus.size(); ++i) {
    std::size_t above = 0;
    for (double v : scores.values()) above += v > taus[i] ? 1 : 0;
    fractions[i] = static_cast<double>(above) / static_cast<double>(scores.size());
  }
  return fractions;
}

IntervalEstimate bootstrap_ci(const ScoreMatrix& scores, const Statistic& statistic, Rng& rng,
                              std::size_t reps, double confidence) {
  demand_non_empty(scores, "bootstrap");
  demand_confidence(confidence, reps);
  ScoreMatrix resampled(scores.runs(), scores.tasks());
  std::vector<double> replicates(reps);
  for (std::size_t i = 0; i < reps; ++i) {
    resample_into(scores, resampled, rng);
    replicates[i] = statistic(resampled);
  }
  return interval_from(statistic(scores), replicates, confidence);
}

std::vector<IntervalEstimate> bootstrap_ci_multi(const ScoreMatrix& scores,
                                                 const MultiStatistic& statistic, Rng& rng,
                                                 std::size_t reps, double confidence) {
  demand_non_empty(scores, "bootstrap");
  demand_confidence(confidence, reps);
  const std::vector<double> points = statistic(scores);
  const std::size_t k = points.size();
  ScoreMatrix resampled(scores.runs(), scores.tasks());
  // One column of replicates per statistic so each can be selected on in place.
  std::vector<std::vector<double>> replicates(k, std::vector<double>(reps));
  for (std::size_t i = 0; i < reps; ++i) {
    resample_into(scores, resampled, rng);
    const std::vector<double> values = statistic(resampled);
    DSP_DEMAND(values.size() == k, "bootstrap: the statistic returned " << values.size()
                                       << " values on a replicate but " << k
                                       << " on the original scores");
    for (std::size_t j = 0; j < k; ++j) replicates[j][i] = values[j];
  }
  std::vector<IntervalEstimate> out(k);
  for (std::size_t j = 0; j < k; ++j) out[j] = interval_from(points[j], replicates[j], confidence);
  return out;
}

IntervalEstimate bootstrap_ci_pair(const ScoreMatrix& x, const ScoreMatrix& y,
                                   const PairStatistic& statistic, Rng& rng, std::size_t reps,
                                   double confidence) {
  demand_non_empty(x, "bootstrap (X)");
  demand_non_empty(y, "bootstrap (Y)");
  DSP_DEMAND(x.tasks() == y.tasks(), "bootstrap of two score sets: X has "
                                         << x.tasks() << " tasks but Y has " << y.tasks()
                                         << "; both must score the same tasks");
  demand_confidence(confidence, reps);
  ScoreMatrix rx(x.runs(), x.tasks());
  ScoreMatrix ry(y.runs(), y.tasks());
  std::vector<double> replicates(reps);
  for (std::size_t i = 0; i < reps; ++i) {
    resample_into(x, rx, rng);
    resample_into(y, ry, rng);
    replicates[i] = statistic(rx, ry);
  }
  return interval_from(statistic(x, y), replicates, confidence);
}

IntervalEstimate probability_of_improvement_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                               Rng& rng, std::size_t reps, double confidence) {
  return bootstrap_ci_pair(
      x, y, [](const ScoreMatrix& a, const ScoreMatrix& b) { return probability_of_improvement(a, b); },
      rng, reps, confidence);
}

IntervalEstimate bootstrap_difference_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                         const Statistic& statistic, Rng& rng, std::size_t reps,
                                         double confidence) {
  return bootstrap_ci_pair(
      x, y, [&](const ScoreMatrix& a, const ScoreMatrix& b) { return statistic(a) - statistic(b); },
      rng, reps, confidence);
}

std::vector<ProfilePoint> performance_profile(const ScoreMatrix& scores,
                                              const std::vector<double>& taus, Rng& rng,
                                              std::size_t reps, double confidence) {
  const std::vector<IntervalEstimate> intervals = bootstrap_ci_multi(
      scores, [&](const ScoreMatrix& s) { return score_distribution(s, taus); }, rng, reps,
      confidence);
  std::vector<ProfilePoint> profile(taus.size());
  for (std::size_t i = 0; i < taus.size(); ++i) profile[i] = {taus[i], intervals[i]};
  return profile;
}

PermutationTest permutation_test_greater(const std::vector<double>& a, const std::vector<double>& b, Rng& rng,
                                         std::size_t monte_carlo) {
  DSP_DEMAND(!a.empty() && !b.empty(), "a permutation test needs runs on both sides, got " << a.size() << " and " << b.size());
  const std::size_t na = a.size(), n = a.size() + b.size();
  std::vector<double> pooled(a);
  pooled.insert(pooled.end(), b.begin(), b.end());
  double total = 0;
  for (double x : pooled) total += x;
  const auto difference = [&](double sum_a) {
    return sum_a / static_cast<double>(na) - (total - sum_a) / static_cast<double>(n - na);
  };
  double observed_a = 0;
  for (double x : a) observed_a += x;
  PermutationTest t;
  t.difference = difference(observed_a);
  // C(n, na) in floating point (exact for the sizes enumerated).
  double splits = 1;
  for (std::size_t k = 1; k <= na; ++k) splits = splits * static_cast<double>(n - na + k) / static_cast<double>(k);
  t.splits = std::round(splits);
  t.min_p = 1.0 / t.splits;
  // A split's difference counts as "at least the observed" within rounding of the sums.
  const double tolerance = 1e-9 * (1.0 + std::abs(t.difference));
  if (t.splits <= kMaxExactSplits) {
    // Every subset of na indices, in lexicographic order.
    std::vector<std::size_t> pick(na);
    for (std::size_t k = 0; k < na; ++k) pick[k] = k;
    double at_least = 0, count = 0;
    while (true) {
      double sum = 0;
      for (std::size_t k : pick) sum += pooled[k];
      count += 1;
      at_least += difference(sum) >= t.difference - tolerance ? 1 : 0;
      std::size_t k = na;
      while (k > 0 && pick[k - 1] == n - na + k - 1) --k;
      if (k == 0) break;
      ++pick[k - 1];
      for (std::size_t j = k; j < na; ++j) pick[j] = pick[j - 1] + 1;
    }
    t.p = at_least / count;
    return t;
  }
  t.exact = false;
  std::vector<std::size_t> order(n);
  double at_least = 0;
  for (std::size_t draw = 0; draw < monte_carlo; ++draw) {
    for (std::size_t k = 0; k < n; ++k) order[k] = k;
    double sum = 0;
    for (std::size_t k = 0; k < na; ++k) {  // a partial Fisher–Yates shuffle: the first na are the split's side a
      std::swap(order[k], order[k + rng.below(n - k)]);
      sum += pooled[order[k]];
    }
    at_least += difference(sum) >= t.difference - tolerance ? 1 : 0;
  }
  t.p = (1 + at_least) / (1 + static_cast<double>(monte_carlo));
  return t;
}

}  // namespace dspbench::report
