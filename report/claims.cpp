#include "report/claims.hpp"

#include <algorithm>
#include <cmath>

#include "report/claim_rules.hpp"

namespace dspbench::report {

namespace claim_rules {

Coverage coverage(const ExpectedStrata& expected, const std::vector<const StrataScores*>& methods) {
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

ExpectedStrata task_noise_strata(const ClaimSpec& spec) {
  ExpectedStrata out;
  for (const auto& t : spec.tasks) {
    std::vector<std::string> s;
    for (const auto& n : spec.noises)
      if (!spec.undefined.count(t + "/" + n)) s.push_back(t + "/" + n);
    out.emplace_back(t, s);
  }
  return out;
}

std::vector<ScoreMatrix> per_task_matrices(const ClaimSpec& spec, const std::vector<const StrataScores*>& methods,
                                           ClaimCheck& c) {
  ExpectedStrata expected;
  for (const auto& t : spec.tasks) expected.push_back({t, {t}});
  const Coverage cov = coverage(expected, methods);
  if (cov.leaves_unjudged(c)) return {};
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

std::string relative_verdict(const IntervalEstimate& ci, double claimed, std::string& why) {
  if (ci.low <= claimed && claimed <= ci.high) {
    if (ci.low > 0) return "reproduced";
    why = " The interval also covers no gain.";
    return "inconclusive";
  }
  why = ci.high < claimed ? " Our gain is smaller than claimed." : " Our gain is larger than claimed.";
  return "not reproduced";
}

}  // namespace claim_rules

namespace {
using namespace claim_rules;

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

const char* kRelativeRule =
    "95 % stratified-bootstrap percentile CI (runs resampled within each task × noise cell, the two methods "
    "independently). Reproduced when the CI covers the claimed gain and lies above 0; not reproduced when it "
    "excludes the claimed gain; inconclusive otherwise.";

struct Pair {
  StrataScores dsp, dp;
};
// The claim's method (its mode, the threshold of each noise) and the method it is compared with
// (matched by method and mix: it has no filter) at the claim's mix, by task/noise.
Pair method_and_versus(const ClaimSpec& s, const std::vector<ResultRecord>& results) {
  auto stratum = [](const ResultRecord& r) { return r.task + "/" + r.noise; };
  Pair p;
  p.dsp = collect(results, [&](const ResultRecord& r) { return own_row(s, r) && r.noise != "none"; }, stratum);
  p.dp = collect(
      results,
      [&](const ResultRecord& r) {
        return r.method == s.versus && r.clean == s.clean && r.perturbed == s.perturbed && r.noise != "none";
      },
      stratum);
  return p;
}

ClaimCheck gain_claim(const ClaimSpec& s, const ClaimInputs& in, bool action) {
  ClaimCheck c;
  const double claimed = action ? 0.31 : 0.28;
  if (action) {
    c.data = "DSP (online, μ̂) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × Gaussian, Poisson, Uniform: 18 cells";
    c.test = std::string("Relative gain as the paper's figure comes out of its table: mean(DSP) / mean(Perturbed) − 1, "
                         "means pooled over the 18 cells (the paper's own cells give +30.8 %). ") + kRelativeRule;
  } else {
    c.data = "DSP (online, μ̂−σ̂) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × Type 1-3 (NeedleReach has no "
             "Type 3): 17 cells";
    c.test = std::string("Relative gain as the paper's figure comes out of its table: per task, mean(DSP) / "
                         "mean(Perturbed) − 1 over its trajectory-level cells, averaged over the 6 tasks (the paper's "
                         "own cells give +27.8 %). ") + kRelativeRule;
  }
  const Pair pair = method_and_versus(s, in.results);
  const Coverage cov = coverage(task_noise_strata(s), {&pair.dsp, &pair.dp});
  if (cov.leaves_unjudged(c)) return c;
  const ScoreMatrix x = matrix_over(pair.dsp, cov.strata), y = matrix_over(pair.dp, cov.strata);
  if (x.empty() || y.empty()) {
    c.verdict = "inconclusive";
    c.evidence = "the cells share no seed, so no rectangular set of runs exists";
    return c;
  }
  std::vector<size_t> task_index;  // stratum → task number, for the per-task aggregation
  std::vector<std::string> task_names;
  for (const auto& stratum : cov.strata) {
    const std::string t = task_of(stratum);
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
  Rng rng = in.root.child(action ? "claim/gain-action" : "claim/gain-trajectory");
  const IntervalEstimate ci = bootstrap_ci_pair(x, y, stat, rng, static_cast<size_t>(in.reps));
  std::string why;
  c.verdict = relative_verdict(ci, claimed, why);
  c.evidence = "gain " + pct_ci(ci) + " over " + std::to_string(x.tasks()) + " cells of " + std::to_string(task_names.size()) +
               " tasks, " + std::to_string(x.runs()) + " / " + std::to_string(y.runs()) + " runs per cell (" +
               s.method_label + " / " + s.versus_label + "); mean " + s.method_label + " " + text::fixed(mean(x), 2) + ", mean " +
               s.versus_label + " " + text::fixed(mean(y), 2) + "." + why;
  return c;
}

ClaimCheck action_gain(const ClaimSpec& s, const ClaimInputs& in) { return gain_claim(s, in, true); }
ClaimCheck trajectory_gain(const ClaimSpec& s, const ClaimInputs& in) { return gain_claim(s, in, false); }

// The method above the one compared with under every noise condition.
ClaimCheck consistent_gain(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "DSP (online, the text's threshold) and Perturbed at (25,25) on the 6 PSM + Bi-PSM tasks × the 6 noise "
           "conditions: 35 cells";
  c.test = "Per noise condition, IQM(DSP) − IQM(Perturbed) over its tasks with a 95 % stratified-bootstrap CI. "
           "Reproduced when all six CIs lie above 0 (an intersection-union test needs no adjustment); not reproduced "
           "when some condition's Bonferroni-adjusted (1 − 0.05/6) CI lies below 0; inconclusive otherwise.";
  const Pair pair = method_and_versus(s, in.results);
  const Coverage cov = coverage(task_noise_strata(s), {&pair.dsp, &pair.dp});
  if (cov.leaves_unjudged(c)) return c;
  bool all_above = true, some_below = false;
  std::string parts;
  for (const auto& n : s.noises) {
    std::vector<std::string> strata;
    for (const auto& stratum : cov.strata)
      if (stratum.substr(stratum.find('/') + 1) == n) strata.push_back(stratum);
    const ScoreMatrix x = matrix_over(pair.dsp, strata), y = matrix_over(pair.dp, strata);
    if (x.empty() || y.empty()) {
      all_above = false;
      parts += (parts.empty() ? "" : "; ") + n + ": no common seeds";
      continue;
    }
    Rng r1 = in.root.child("claim/consistent/" + n), r2 = in.root.child("claim/consistent-bonferroni/" + n);
    const auto ci = bootstrap_difference_ci(x, y, kIqm, r1, in.reps);
    const auto wide = bootstrap_difference_ci(x, y, kIqm, r2, in.reps, 1 - 0.05 / s.noises.size());
    all_above = all_above && ci.low > 0;
    some_below = some_below || wide.high < 0;
    parts += (parts.empty() ? "" : "; ") + n + " " + fmt_ci(ci) + (wide.high < 0 ? " (below 0 after Bonferroni)" : "");
  }
  c.verdict = all_above ? "reproduced" : some_below ? "not reproduced" : "inconclusive";
  c.evidence = "IQM difference per condition: " + parts + ".";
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

const Registry<ClaimEntry>& claim_registry() {
  const std::vector<std::string> pair = {"method", "versus", "mode", "threshold", "mix", "tasks", "noises"};
  static const Registry<ClaimEntry> registry(
      "claim",
      {
          {"action_gain",
           "+31 % average success-rate gain of DSP over Perturbed under action-level perturbations (abstract; "
           "Table noise_imperfect)",
           pair, 0, 0, 0, true, &action_gain},
          {"trajectory_gain",
           "+28 % average success-rate gain of DSP over Perturbed under trajectory-level perturbations (abstract; "
           "Table noise_imperfect)",
           pair, 0, 0, 0, true, &trajectory_gain},
          {"consistent_gain",
           "DSP \"consistently improves policy performance across different noise conditions\" over Perturbed "
           "(Table noise_imperfect)",
           pair, 0, 0, 0, true, &consistent_gain},
          {"beats_baseline",
           "DSP outperforms the baselines in the complex (PSM and Bi-PSM) tasks with 100 clean demonstrations; "
           "here against BC, the baseline the suite runs (Table comparing with baselines)",
           {"method", "versus", "mode", "threshold", "mix", "tasks"}, 0, 0, 0, false, &beats_baseline},
          {"dex_gain",
           "On BiPegTransfer the diffusion policy achieves +355 % IQM over DEX, the strongest baseline (Main Results)",
           {"method", "mode", "threshold", "mix", "tasks", "paper"}, 1, 0, 0, false, &dex_gain},
          {"online_beats_offline", "Online filtering beats offline filtering under action-level noise (Table offline_and_online)",
           {"method", "mode", "versus_mode", "threshold", "mix", "tasks", "noises"}, 0, 1, 0, false, &online_beats_offline},
          {"saturation", "DSP saturates by 75-100 clean episodes (Table different_num_of_demos)",
           {"method", "mode", "threshold", "clean", "tasks"}, 0, 0, 3, false, &saturation},
          {"filter_rises",
           "The filter's recall and accuracy rise along stage 2 (figure: NeedlePick, GauzeRetrieve, BiPegTransfer)",
           {"method", "mode", "tasks"}, 0, 0, 0, false, &filter_rises},
      });
  return registry;
}

std::vector<ClaimCheck> check_claims(const std::vector<ClaimSpec>& claims, const std::vector<ResultRecord>& results,
                                     const FilterLogs& logs, uint64_t seed, int reps,
                                     const std::map<std::string, PaperValue>& reported) {
  const Rng root(seed);
  // The claims are about DSP as the paper writes it (only D̃ filtered); rows of the clean-too
  // reading (--filter-clean true) are left out.
  std::vector<ResultRecord> paper_reading;
  for (const auto& r : results)
    if (!r.filtered() || !r.filter_clean) paper_reading.push_back(r);
  const ClaimInputs in{paper_reading, logs, root, reps, reported};
  std::vector<ClaimCheck> out;
  for (const auto& spec : claims) {
    const ClaimEntry& entry = claim_registry().find(spec.name);
    ClaimCheck c = entry.check(spec, in);
    c.claim = entry.wording;
    if (entry.collapse_note) {
      // A filter that kept (almost) nothing makes its cells the stage-1 policy (or D alone): the
      // claims that rest on them say which, with the measured γ.
      std::vector<ResultRecord> behind;
      for (const auto& r : paper_reading)
        if (own_row(spec, r)) behind.push_back(r);
      const std::vector<std::string> collapses = filter_collapses(behind);
      if (!collapses.empty()) {
        std::string note = " Filter collapses among these cells:";
        for (const auto& line : collapses) note += " " + line;
        c.evidence += note;
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace dspbench::report
