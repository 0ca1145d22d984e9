#include "report/claims.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>

#include "core/number_text.hpp"
#include "core/rng.hpp"

namespace dspbench::report {

namespace {
std::string fmt(double x, int digits = 2) { return text::fixed(x, digits); }
std::string fmt_ci(const IntervalEstimate& e, int digits = 2) {
  return fmt(e.point, digits) + " [" + fmt(e.low, digits) + ", " + fmt(e.high, digits) + "]";
}
// A relative gain as a percentage; a replicate whose baseline mean is 0 is unbounded.
constexpr double kUnbounded = 1e9;
std::string pct(double g) { return g >= kUnbounded / 2 ? "+inf %" : (g >= 0 ? "+" : "") + fmt(100 * g, 1) + " %"; }
std::string pct_ci(const IntervalEstimate& e) { return pct(e.point) + " [" + pct(e.low) + ", " + pct(e.high) + "]"; }

bool trajectory_noise(const std::string& n) { return n.rfind("type", 0) == 0; }

const std::vector<std::string>& manipulation_tasks() { return paper_manipulation_tasks(); }
// NeedleReach has no Type 3 perturbation (the paper prints -- there; the grid skips it).
bool defined(const std::string& task, const std::string& noise) { return !(task == "NeedleReach" && noise == "type3"); }

template <class Pick, class Stratum>
StrataScores collect(const std::vector<ResultRecord>& results, Pick pick, Stratum stratum) {
  StrataScores out;
  for (const auto& r : results)
    if (pick(r)) out[stratum(r)][r.seed] = r.success_rate;
  return out;
}

// The strata a claim needs, grouped by task; what of them both methods ran.
struct Coverage {
  std::vector<std::string> strata;  // present for every method, in expected order
  int tasks_complete = 0, tasks_expected = 0, strata_expected = 0;
  bool complete() const { return tasks_complete == tasks_expected; }
  std::string incomplete_verdict() const {
    std::string v = "inconclusive: " + std::to_string(tasks_complete) + " of " + std::to_string(tasks_expected) + " tasks run";
    if (strata_expected != tasks_expected)  // a task counts once all its cells ran
      v += " (" + std::to_string(strata.size()) + " of " + std::to_string(strata_expected) + " cells)";
    return v;
  }
  std::string shortfall() const {
    return "has runs for " + std::to_string(strata.size()) + " of the " + std::to_string(strata_expected) +
           " cells it needs (" + std::to_string(tasks_complete) + " of " + std::to_string(tasks_expected) +
           " tasks complete); a claim about the whole set is not judged on part of it.";
  }
};
// `expected`: task → its strata names.
Coverage coverage(const std::vector<std::pair<std::string, std::vector<std::string>>>& expected,
                  const std::vector<const StrataScores*>& methods) {
  Coverage c;
  c.tasks_expected = static_cast<int>(expected.size());
  for (const auto& [task, strata] : expected) {
    bool all = true;
    for (const auto& s : strata) {
      ++c.strata_expected;
      bool here = true;
      for (const auto* m : methods) here = here && m->count(s) && !m->at(s).empty();
      if (here) c.strata.push_back(s);
      all = all && here;
    }
    c.tasks_complete += all;
  }
  return c;
}

std::vector<std::pair<std::string, std::vector<std::string>>> task_noise_strata(const std::vector<std::string>& tasks,
                                                                               const std::vector<std::string>& noises) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& t : tasks) {
    std::vector<std::string> s;
    for (const auto& n : noises)
      if (defined(t, n)) s.push_back(t + "/" + n);
    out.emplace_back(t, s);
  }
  return out;
}

std::string task_of(const std::string& stratum) { return stratum.substr(0, stratum.find('/')); }

// Per-stratum means of a matrix.
std::vector<double> stratum_means(const ScoreMatrix& m) {
  std::vector<double> out;
  for (size_t t = 0; t < m.tasks(); ++t) {
    double s = 0;
    for (double v : m.task(t)) s += v;
    out.push_back(s / m.runs());
  }
  return out;
}
double ratio_gain(double num, double den) {
  if (den > 0) return num / den - 1;
  return num > 0 ? kUnbounded : 0.0;  // 0/0: neither method scores, no gain
}

// Reproduced: the CI covers the claimed gain and excludes no gain; not reproduced: it excludes
// the claimed gain; inconclusive: it covers both.
std::string relative_verdict(const IntervalEstimate& ci, double claimed, std::string& why) {
  if (ci.low <= claimed && claimed <= ci.high) {
    if (ci.low > 0) return "reproduced";
    why = " The interval also covers no gain.";
    return "inconclusive";
  }
  why = ci.high < claimed ? " Our gain is smaller than claimed." : " Our gain is larger than claimed.";
  return "not reproduced";
}
std::string difference_verdict(const IntervalEstimate& ci) {
  return ci.low > 0 ? "reproduced" : (ci.high < 0 ? "not reproduced" : "inconclusive");
}

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };
const Statistic kMean = [](const ScoreMatrix& m) { return mean(m); };

const char* kRelativeRule =
    "95 % stratified-bootstrap percentile CI (runs resampled within each task × noise cell, the two methods "
    "independently). Reproduced when the CI covers the claimed gain and lies above 0; not reproduced when it "
    "excludes the claimed gain; inconclusive otherwise.";

struct Pair {
  StrataScores dsp, dp;
};
// DSP (online, the text's threshold) and Perturbed at (25,25), by task/noise.
Pair dsp_and_perturbed(const std::vector<ResultRecord>& results) {
  auto stratum = [](const ResultRecord& r) { return r.task + "/" + r.noise; };
  Pair p;
  p.dsp = collect(
      results,
      [](const ResultRecord& r) {
        return r.method == "dsp" && r.clean == 25 && r.perturbed == 25 && r.mode == "online" && r.noise != "none" &&
               r.threshold == (trajectory_noise(r.noise) ? "strict" : "mean");
      },
      stratum);
  p.dp = collect(
      results, [](const ResultRecord& r) { return r.method == "dp" && r.clean == 25 && r.perturbed == 25 && r.noise != "none"; },
      stratum);
  return p;
}

ClaimCheck gain_claim(const Pair& pair, bool action, const Rng& root, int reps) {
  ClaimCheck c;
  const std::vector<std::string> noises =
      action ? std::vector<std::string>{"gaussian", "poisson", "uniform"} : std::vector<std::string>{"type1", "type2", "type3"};
  const double claimed = action ? 0.31 : 0.28;
  if (action) {
    c.claim = "+31 % average success-rate gain of DSP over Perturbed under action-level perturbations (abstract; "
              "Table noise_imperfect)";
    c.data = "DSP (online, μ̂) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × Gaussian, Poisson, Uniform: 18 cells";
    c.test = std::string("Relative gain as the paper's figure comes out of its table: mean(DSP) / mean(Perturbed) − 1, "
                         "means pooled over the 18 cells (the paper's own cells give +30.8 %). ") + kRelativeRule;
  } else {
    c.claim = "+28 % average success-rate gain of DSP over Perturbed under trajectory-level perturbations (abstract; "
              "Table noise_imperfect)";
    c.data = "DSP (online, μ̂−σ̂) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × Type 1-3 (NeedleReach has no "
             "Type 3): 17 cells";
    c.test = std::string("Relative gain as the paper's figure comes out of its table: per task, mean(DSP) / "
                         "mean(Perturbed) − 1 over its trajectory-level cells, averaged over the 6 tasks (the paper's "
                         "own cells give +27.8 %). ") + kRelativeRule;
  }
  const Coverage cov = coverage(task_noise_strata(manipulation_tasks(), noises), {&pair.dsp, &pair.dp});
  if (!cov.complete()) {
    c.verdict = cov.incomplete_verdict();
    c.evidence = "The run set " + cov.shortfall();
    return c;
  }
  const ScoreMatrix x = matrix_over(pair.dsp, cov.strata), y = matrix_over(pair.dp, cov.strata);
  if (x.empty() || y.empty()) {
    c.verdict = "inconclusive";
    c.evidence = "the cells share no seed, so no rectangular set of runs exists";
    return c;
  }
  std::vector<size_t> task_index;  // stratum → task number, for the per-task aggregation
  std::vector<std::string> task_names;
  for (const auto& s : cov.strata) {
    const std::string t = task_of(s);
    auto it = std::find(task_names.begin(), task_names.end(), t);
    if (it == task_names.end()) task_names.push_back(t), it = task_names.end() - 1;
    task_index.push_back(static_cast<size_t>(it - task_names.begin()));
  }
  const PairStatistic stat = [action, task_index, n_tasks = task_names.size()](const ScoreMatrix& a, const ScoreMatrix& b) {
    const auto ma = stratum_means(a), mb = stratum_means(b);
    if (action) {
      double sa = 0, sb = 0;
      for (size_t i = 0; i < ma.size(); ++i) sa += ma[i], sb += mb[i];
      return ratio_gain(sa, sb);
    }
    std::vector<double> sa(n_tasks, 0), sb(n_tasks, 0);
    for (size_t i = 0; i < ma.size(); ++i) sa[task_index[i]] += ma[i], sb[task_index[i]] += mb[i];
    double g = 0;
    for (size_t t = 0; t < n_tasks; ++t) g += std::min(ratio_gain(sa[t], sb[t]), kUnbounded);
    return std::min(g / n_tasks, kUnbounded);
  };
  Rng rng = root.child(action ? "claim/gain-action" : "claim/gain-trajectory");
  const IntervalEstimate ci = bootstrap_ci_pair(x, y, stat, rng, static_cast<size_t>(reps));
  std::string why;
  c.verdict = relative_verdict(ci, claimed, why);
  c.evidence = "gain " + pct_ci(ci) + " over " + std::to_string(x.tasks()) + " cells of " + std::to_string(task_names.size()) +
               " tasks, " + std::to_string(x.runs()) + " / " + std::to_string(y.runs()) +
               " runs per cell (DSP / Perturbed); mean DSP " + fmt(mean(x)) + ", mean Perturbed " + fmt(mean(y)) + "." + why;
  return c;
}
}  // namespace

ScoreMatrix matrix_over(const StrataScores& groups, const std::vector<std::string>& strata) {
  if (strata.empty()) return {};
  std::vector<uint64_t> common;
  for (const auto& [s, v] : groups.at(strata.front())) {
    bool all = true;
    for (const auto& k : strata) all = all && groups.at(k).count(s);
    if (all) common.push_back(s);
  }
  if (common.empty()) return {};
  std::vector<std::vector<double>> cols;
  for (const auto& k : strata) {
    std::vector<double> c;
    for (uint64_t s : common) c.push_back(groups.at(k).at(s));
    cols.push_back(c);
  }
  return ScoreMatrix::from_task_columns(cols, strata);
}

// The methods' scores over the 6 manipulation tasks (one stratum a task) as matrices over the
// strata they all have; empty, with `c`'s verdict and evidence saying why, when the run set
// cannot decide (a task missing, or no seed in common).
std::vector<ScoreMatrix> per_task_matrices(const std::vector<const StrataScores*>& methods, ClaimCheck& c) {
  std::vector<std::pair<std::string, std::vector<std::string>>> expected;
  for (const auto& t : manipulation_tasks()) expected.push_back({t, {t}});
  const Coverage cov = coverage(expected, methods);
  if (!cov.complete()) {
    c.verdict = cov.incomplete_verdict();
    c.evidence = "The run set " + cov.shortfall();
    return {};
  }
  std::vector<ScoreMatrix> out;
  for (const auto* m : methods) {
    out.push_back(matrix_over(*m, cov.strata));
    if (out.back().empty()) {
      c.verdict = "inconclusive";
      c.evidence = "the tasks share no seed";
      return {};
    }
  }
  return out;
}

static std::vector<ClaimCheck> check_paper_reading_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs,
                                                          const Rng& root, int reps,
                                                          const std::map<std::string, PaperValue>& reported);

std::vector<ClaimCheck> check_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs, uint64_t seed,
                                     int reps, const std::map<std::string, PaperValue>& reported) {
  std::vector<ClaimCheck> out;
  const Rng root(seed);
  // The claims are about DSP as the paper writes it (only D̃ filtered); rows of the clean-too
  // reading (--filter-clean true) are left out.
  std::vector<ResultRecord> paper_reading;
  for (const auto& r : results)
    if (r.method != "dsp" || !r.filter_clean) paper_reading.push_back(r);
  return check_paper_reading_claims(paper_reading, logs, root, reps, reported);
}

static std::vector<ClaimCheck> check_paper_reading_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs,
                                                          const Rng& root, int reps,
                                                          const std::map<std::string, PaperValue>& reported) {
  std::vector<ClaimCheck> out;
  const Pair pair = dsp_and_perturbed(results);
  out.push_back(gain_claim(pair, true, root, reps));
  out.push_back(gain_claim(pair, false, root, reps));

  {  // DSP above Perturbed under every noise condition.
    ClaimCheck c;
    c.claim = "DSP \"consistently improves policy performance across different noise conditions\" over Perturbed "
              "(Table noise_imperfect)";
    c.data = "DSP (online, the text's threshold) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × the 6 noise "
             "conditions: 35 cells";
    c.test = "Per noise condition, IQM(DSP) − IQM(Perturbed) over its tasks with a 95 % stratified-bootstrap CI. "
             "Reproduced when all six CIs lie above 0 (an intersection-union test needs no adjustment); not reproduced "
             "when some condition's Bonferroni-adjusted (1 − 0.05/6) CI lies below 0; inconclusive otherwise.";
    const std::vector<std::string> noises = {"gaussian", "poisson", "uniform", "type1", "type2", "type3"};
    const Coverage cov = coverage(task_noise_strata(manipulation_tasks(), noises), {&pair.dsp, &pair.dp});
    if (!cov.complete()) {
      c.verdict = cov.incomplete_verdict();
      c.evidence = "The run set " + cov.shortfall();
    } else {
      bool all_above = true, some_below = false;
      std::string parts;
      for (const auto& n : noises) {
        std::vector<std::string> strata;
        for (const auto& s : cov.strata)
          if (s.substr(s.find('/') + 1) == n) strata.push_back(s);
        const ScoreMatrix x = matrix_over(pair.dsp, strata), y = matrix_over(pair.dp, strata);
        if (x.empty() || y.empty()) {
          all_above = false;
          parts += (parts.empty() ? "" : "; ") + n + ": no common seeds";
          continue;
        }
        Rng r1 = root.child("claim/consistent/" + n), r2 = root.child("claim/consistent-bonferroni/" + n);
        const auto ci = bootstrap_difference_ci(x, y, kIqm, r1, reps);
        const auto wide = bootstrap_difference_ci(x, y, kIqm, r2, reps, 1 - 0.05 / noises.size());
        all_above = all_above && ci.low > 0;
        some_below = some_below || wide.high < 0;
        parts += (parts.empty() ? "" : "; ") + n + " " + fmt_ci(ci) + (wide.high < 0 ? " (below 0 after Bonferroni)" : "");
      }
      c.verdict = all_above ? "reproduced" : some_below ? "not reproduced" : "inconclusive";
      c.evidence = "IQM difference per condition: " + parts + ".";
    }
    out.push_back(c);
  }
  {  // DSP above BC with 100 clean demonstrations.
    ClaimCheck c;
    c.claim = "DSP outperforms the baselines in the complex (PSM and Bi-PSM) tasks with 100 clean demonstrations; "
              "here against BC, the baseline the suite runs (Table comparing with baselines)";
    c.data = "BC and DSP (online, μ̂) with 100 clean episodes on the 6 PSM + Bi-PSM tasks";
    c.test = "IQM(DSP) − IQM(BC) over the 6 task strata, 95 % stratified-bootstrap CI. Reproduced when it lies above 0, "
             "not reproduced when below 0, inconclusive otherwise.";
    auto task = [](const ResultRecord& r) { return r.task; };
    const auto dsp = collect(results, [](const ResultRecord& r) {
      return r.method == "dsp" && r.clean == 100 && r.perturbed == 0 && r.mode == "online" && r.threshold == "mean";
    }, task);
    const auto bc = collect(results, [](const ResultRecord& r) { return r.method == "bc" && r.clean == 100 && r.perturbed == 0; }, task);
    const auto m = per_task_matrices({&dsp, &bc}, c);
    if (!m.empty()) {
      const ScoreMatrix &x = m[0], &y = m[1];
      Rng r = root.child("claim/dsp-vs-bc");
      const auto ci = bootstrap_difference_ci(x, y, kIqm, r, reps);
      c.verdict = difference_verdict(ci);
      c.evidence = "IQM DSP " + fmt(iqm(x)) + " vs BC " + fmt(iqm(y)) + " over 6 tasks × " + std::to_string(x.runs()) +
                   " runs; difference " + fmt_ci(ci) + ".";
    }
    out.push_back(c);
  }
  {  // +355 % on BiPegTransfer against DEX.
    ClaimCheck c;
    c.claim = "On BiPegTransfer the diffusion policy achieves +355 % IQM over DEX, the strongest baseline (Main Results)";
    c.data = "DSP (online, μ̂) with 100 clean episodes on BiPegTransfer; DEX is not run by the suite, so the paper's "
             "printed DEX value is the reference";
    c.test = "IQM(ours) / DEX(paper) − 1 (the paper's 0.82 / 0.18 − 1 = +355.6 %), CI from the bootstrap CI of our IQM. " +
             std::string("Reproduced when the CI covers +355 % and lies above 0; not reproduced when it excludes +355 %.");
    std::vector<double> v;
    for (const auto& r : results)
      if (r.task == "BiPegTransfer" && r.method == "dsp" && r.clean == 100 && r.perturbed == 0 && r.mode == "online" &&
          r.threshold == "mean")
        v.push_back(r.success_rate);
    const auto dex = reported.find(reported_key("baselines", "BiPegTransfer", "DEX"));
    if (v.empty()) {
      c.verdict = "inconclusive: 0 of 1 tasks run";
      c.evidence = "no DSP runs with 100 clean episodes on BiPegTransfer";
    } else if (dex == reported.end() || dex->second.value == "--" || std::stod(dex->second.value) <= 0) {
      c.verdict = "inconclusive";
      c.evidence = "the paper's DEX value on BiPegTransfer is not available (reported.csv)";
    } else {
      const double d = std::stod(dex->second.value);
      Rng r = root.child("claim/bipeg-dex");
      const auto e = bootstrap_ci(ScoreMatrix::from_task_columns({v}, {"BiPegTransfer"}), kIqm, r, reps);
      const IntervalEstimate g{e.point / d - 1, e.low / d - 1, e.high / d - 1};
      std::string why;
      c.verdict = relative_verdict(g, 3.55, why);
      c.evidence = "IQM DSP " + fmt_ci(e) + " over " + std::to_string(v.size()) + " runs against DEX " + dex->second.value +
                   ": gain " + pct_ci(g) + "." + why;
    }
    out.push_back(c);
  }
  {  // Online beats offline for action-level noise.
    ClaimCheck c;
    c.claim = "Online filtering beats offline filtering under action-level noise (Table offline_and_online)";
    c.data = "DSP online and offline (μ̂) at (25,25), Gaussian noise, on the 6 PSM + Bi-PSM tasks";
    c.test = "IQM(online) − IQM(offline) over the 6 task strata, 95 % stratified-bootstrap CI; P(online > offline) "
             "for information. Reproduced when the CI lies above 0, not reproduced when below 0.";
    auto task = [](const ResultRecord& r) { return r.task; };
    auto pick = [](const std::string& mode) {
      return [mode](const ResultRecord& r) {
        return r.method == "dsp" && r.mode == mode && r.threshold == "mean" && r.clean == 25 && r.perturbed == 25 &&
               r.noise == "gaussian";
      };
    };
    const auto on = collect(results, pick("online"), task), off = collect(results, pick("offline"), task);
    const auto m = per_task_matrices({&on, &off}, c);
    if (!m.empty()) {
      const ScoreMatrix &x = m[0], &y = m[1];
      Rng r1 = root.child("claim/online/diff"), r2 = root.child("claim/online/poi");
      const auto diff = bootstrap_difference_ci(x, y, kIqm, r1, reps);
      const auto poi = probability_of_improvement_ci(x, y, r2, 2000);
      c.verdict = difference_verdict(diff);
      c.evidence = "IQM online " + fmt(iqm(x)) + " vs offline " + fmt(iqm(y)) + "; difference " + fmt_ci(diff) +
                   "; P(online > offline) " + fmt_ci(poi) + ".";
    }
    out.push_back(c);
  }
  {  // DSP saturates by 75-100 clean episodes.
    ClaimCheck c;
    c.claim = "DSP saturates by 75-100 clean episodes (Table different_num_of_demos)";
    c.data = "DSP (online, μ̂) with 10, 75 and 100 clean episodes on the 6 PSM + Bi-PSM tasks";
    c.test = "IQM(100) − IQM(75) and IQM(75) − IQM(10) over the 6 task strata, 95 % stratified-bootstrap CIs. "
             "Reproduced when 100 vs 75 is indistinguishable (CI covers 0, width ≤ 0.2) after growth from 10 (CI above 0); "
             "not reproduced when 100 is still above 75.";
    auto task = [](const ResultRecord& r) { return r.task; };
    auto pick = [](int n) {
      return [n](const ResultRecord& r) {
        return r.method == "dsp" && r.clean == n && r.perturbed == 0 && r.mode == "online" && r.threshold == "mean";
      };
    };
    const auto g10 = collect(results, pick(10), task), g75 = collect(results, pick(75), task), g100 = collect(results, pick(100), task);
    const auto m = per_task_matrices({&g10, &g75, &g100}, c);
    if (!m.empty()) {
      const ScoreMatrix &m10 = m[0], &m75 = m[1], &m100 = m[2];
      Rng r1 = root.child("claim/saturation/100-75"), r2 = root.child("claim/saturation/75-10");
      const auto late = bootstrap_difference_ci(m100, m75, kIqm, r1, reps);
      const auto early = bootstrap_difference_ci(m75, m10, kIqm, r2, reps);
      c.verdict = late.low > 0 ? "not reproduced"
                  : (late.high >= 0 && late.width() <= 0.2 && early.low > 0) ? "reproduced"
                                                                             : "inconclusive";
      c.evidence = "IQM(100) − IQM(75) = " + fmt_ci(late) + "; IQM(75) − IQM(10) = " + fmt_ci(early) + ".";
    }
    out.push_back(c);
  }
  {  // Recall and accuracy rise along stage 2.
    ClaimCheck c;
    c.claim = "The filter's recall and accuracy rise along stage 2 (figure: NeedlePick, GauzeRetrieve, BiPegTransfer)";
    c.data = "online DSP runs with filter logs (DIR/cells/<config_hash>.filter.csv, at least 3 points) on NeedlePick, "
             "GauzeRetrieve and BiPegTransfer";
    c.test = "Per run, mean of the last third of the log − mean of the first third; mean over runs within each "
             "cell, 95 % stratified-bootstrap CI over the cells. Reproduced when the CIs of recall and accuracy both lie "
             "above 0; not reproduced when either lies below 0.";
    const std::vector<std::string> figure_tasks = {"NeedlePick", "GauzeRetrieve", "BiPegTransfer"};
    StrataScores recall_rise, accuracy_rise;
    std::set<std::string> tasks_with_logs;
    for (const auto& r : results) {
      const auto it = logs.find(r.config_hash);
      if (r.method != "dsp" || r.mode != "online" || it == logs.end() || it->second.size() < 3) continue;
      if (std::find(figure_tasks.begin(), figure_tasks.end(), r.task) == figure_tasks.end()) continue;
      const auto& log = it->second;
      const size_t third = log.size() / 3;
      auto avg = [&](size_t from, size_t to, bool recall) {
        double s = 0;
        int n = 0;
        for (size_t i = from; i < to; ++i) {
          const double v = recall ? log[i].recall : log[i].accuracy;
          if (std::isfinite(v)) s += v, ++n;
        }
        return n ? s / n : NAN;
      };
      const std::string stratum = r.task + "/" + r.noise + "/" + std::to_string(r.clean) + "," + std::to_string(r.perturbed) + "/" + r.threshold;
      const double dr = avg(log.size() - third, log.size(), true) - avg(0, third, true);
      const double da = avg(log.size() - third, log.size(), false) - avg(0, third, false);
      if (std::isfinite(dr)) recall_rise[stratum][r.seed] = dr;
      if (std::isfinite(da)) accuracy_rise[stratum][r.seed] = da;
      if (std::isfinite(dr) && std::isfinite(da)) tasks_with_logs.insert(r.task);
    }
    std::vector<std::string> rs, as;
    for (const auto& [k, v] : recall_rise) rs.push_back(k);
    for (const auto& [k, v] : accuracy_rise) as.push_back(k);
    const ScoreMatrix mr = matrix_over(recall_rise, rs), ma = matrix_over(accuracy_rise, as);
    if (tasks_with_logs.size() < figure_tasks.size()) {
      c.verdict = "inconclusive: " + std::to_string(tasks_with_logs.size()) + " of 3 tasks run";
      c.evidence = "filter logs found on " + std::to_string(tasks_with_logs.size()) + " of the figure's 3 tasks";
    } else if (mr.empty() || ma.empty()) {
      c.verdict = "inconclusive";
      c.evidence = "the logged cells share no seed";
    } else {
      Rng r1 = root.child("claim/filter/recall"), r2 = root.child("claim/filter/accuracy");
      const auto er = bootstrap_ci(mr, kMean, r1, reps), ea = bootstrap_ci(ma, kMean, r2, reps);
      c.verdict = (er.low > 0 && ea.low > 0) ? "reproduced" : (er.high < 0 || ea.high < 0) ? "not reproduced" : "inconclusive";
      c.evidence = "mean rise of recall " + fmt_ci(er, 3) + ", of accuracy " + fmt_ci(ea, 3) + ", over " +
                   std::to_string(mr.tasks()) + " cells × " + std::to_string(mr.runs()) + " runs.";
    }
    out.push_back(c);
  }
  // A filter that kept (almost) nothing makes its DSP cells the stage-1 policy (or D alone): the
  // claims that rest on the (25,25) cells say which, with the measured γ.
  std::vector<ResultRecord> behind;
  for (const auto& r : results)
    if (r.method == "dsp" && r.clean == 25 && r.perturbed == 25 && r.mode == "online" &&
        r.threshold == (trajectory_noise(r.noise) ? "strict" : "mean"))
      behind.push_back(r);
  const std::vector<std::string> collapses = filter_collapses(behind);
  if (!collapses.empty()) {
    std::string note = " Filter collapses among these cells:";
    for (const auto& line : collapses) note += " " + line;
    for (size_t i = 0; i < out.size() && i < 3; ++i) out[i].evidence += note;
  }
  return out;
}

}  // namespace dspbench::report
