// The claims on clean data (against the baseline, against the paper's DEX, saturation) and on
// the filter (online against offline, recall and accuracy along stage 2).
#include <cmath>
#include <set>

#include "report/claim_rules.hpp"

namespace dspbench::report::claim_rules {

namespace {
std::string task_of_row(const ResultRecord& r) { return r.task; }
}  // namespace

ClaimCheck beats_baseline(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "BC and DSP (online, μ̂) with 100 clean episodes on the 6 PSM + Bi-PSM tasks";
  c.test = "IQM(DSP) − IQM(BC) over the 6 task strata, 95 % stratified-bootstrap CI. Reproduced when it lies above 0, "
           "not reproduced when below 0, inconclusive otherwise.";
  const auto own = collect(in.results, [&](const ResultRecord& r) { return own_row(s, r); }, task_of_row);
  const auto versus = collect(
      in.results, [&](const ResultRecord& r) { return r.method == s.versus && r.clean == s.clean && r.perturbed == s.perturbed; },
      task_of_row);
  const auto m = per_task_matrices(s, {&own, &versus}, c);
  if (!m.empty()) {
    const ScoreMatrix &x = m[0], &y = m[1];
    Rng r = in.root.child("claim/dsp-vs-bc");
    const auto ci = bootstrap_difference_ci(x, y, kIqm, r, in.reps);
    c.verdict = difference_verdict(ci);
    c.evidence = "IQM " + s.method_label + " " + text::fixed(iqm(x), 2) + " vs " + s.versus_label + " " + text::fixed(iqm(y), 2) + " over " +
                 std::to_string(s.tasks.size()) + " tasks × " + std::to_string(x.runs()) + " runs; difference " + fmt_ci(ci) + ".";
  }
  return c;
}

// The gain over a value the paper prints (its DEX column), which the suite does not run.
ClaimCheck dex_gain(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "DSP (online, μ̂) with 100 clean episodes on BiPegTransfer; DEX is not run by the suite, so the paper's "
           "printed DEX value is the reference";
  c.test = "IQM(ours) / DEX(paper) − 1 (the paper's 0.82 / 0.18 − 1 = +355.6 %), CI from the bootstrap CI of our IQM. " +
           std::string("Reproduced when the CI covers +355 % and lies above 0; not reproduced when it excludes +355 %.");
  const std::string& task = s.tasks.front();
  const std::string column = s.paper.substr(s.paper.rfind('|') + 1);  // reported_key: table|row|column
  std::vector<double> v;
  for (const auto& r : in.results)
    if (r.task == task && own_row(s, r)) v.push_back(r.success_rate);
  const auto paper = in.reported.find(s.paper);
  if (v.empty()) {
    c.verdict = "inconclusive: 0 of 1 tasks run";
    c.evidence = "no " + s.method_label + " runs with " + std::to_string(s.clean) + " clean episodes on " + task;
  } else if (paper == in.reported.end() || paper->second.value == "--" || std::stod(paper->second.value) <= 0) {
    c.verdict = "inconclusive";
    c.evidence = "the paper's " + column + " value on " + task + " is not available (reported.csv)";
  } else {
    const double d = std::stod(paper->second.value);
    Rng r = in.root.child("claim/bipeg-dex");
    const auto e = bootstrap_ci(ScoreMatrix::from_task_columns({v}, {task}), kIqm, r, in.reps);
    const IntervalEstimate g{e.point / d - 1, e.low / d - 1, e.high / d - 1};
    std::string why;
    c.verdict = relative_verdict(g, 3.55, why);
    c.evidence = "IQM " + s.method_label + " " + fmt_ci(e) + " over " + std::to_string(v.size()) + " runs against " + column +
                 " " + paper->second.value + ": gain " + pct_ci(g) + "." + why;
  }
  return c;
}

ClaimCheck online_beats_offline(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "DSP online and offline (μ̂) at (25,25), Gaussian noise, on the 6 PSM + Bi-PSM tasks";
  c.test = "IQM(online) − IQM(offline) over the 6 task strata, 95 % stratified-bootstrap CI; P(online > offline) "
           "for information. Reproduced when the CI lies above 0, not reproduced when below 0.";
  const std::string& noise = s.noises.front();
  auto pick = [&](const std::string& mode) {
    return [&s, &noise, mode](const ResultRecord& r) {
      return r.method == s.method && r.mode == mode && r.threshold == s.threshold.of(r.noise) && r.clean == s.clean &&
             r.perturbed == s.perturbed && r.noise == noise;
    };
  };
  const auto on = collect(in.results, pick(s.mode), task_of_row), off = collect(in.results, pick(s.versus_mode), task_of_row);
  const auto m = per_task_matrices(s, {&on, &off}, c);
  if (!m.empty()) {
    const ScoreMatrix &x = m[0], &y = m[1];
    Rng r1 = in.root.child("claim/online/diff"), r2 = in.root.child("claim/online/poi");
    const auto diff = bootstrap_difference_ci(x, y, kIqm, r1, in.reps);
    const auto poi = probability_of_improvement_ci(x, y, r2, 2000);
    c.verdict = difference_verdict(diff);
    c.evidence = "IQM " + s.mode + " " + text::fixed(iqm(x), 2) + " vs " + s.versus_mode + " " + text::fixed(iqm(y), 2) + "; difference " +
                 fmt_ci(diff) + "; P(" + s.mode + " > " + s.versus_mode + ") " + fmt_ci(poi) + ".";
  }
  return c;
}

// Saturation: the largest count indistinguishable from the middle one, after growth from the smallest.
ClaimCheck saturation(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "DSP (online, μ̂) with 10, 75 and 100 clean episodes on the 6 PSM + Bi-PSM tasks";
  c.test = "IQM(100) − IQM(75) and IQM(75) − IQM(10) over the 6 task strata, 95 % stratified-bootstrap CIs. "
           "Reproduced when 100 vs 75 is indistinguishable (CI covers 0, width ≤ 0.2) after growth from 10 (CI above 0); "
           "not reproduced when 100 is still above 75.";
  auto pick = [&](int n) {
    return [&s, n](const ResultRecord& r) {
      return r.method == s.method && r.clean == n && r.perturbed == s.perturbed && r.mode == s.mode &&
             r.threshold == s.threshold.of(r.noise);
    };
  };
  const std::string low = std::to_string(s.clean_counts[0]), middle = std::to_string(s.clean_counts[1]),
                    high = std::to_string(s.clean_counts[2]);
  const auto g_low = collect(in.results, pick(s.clean_counts[0]), task_of_row);
  const auto g_middle = collect(in.results, pick(s.clean_counts[1]), task_of_row);
  const auto g_high = collect(in.results, pick(s.clean_counts[2]), task_of_row);
  const auto m = per_task_matrices(s, {&g_low, &g_middle, &g_high}, c);
  if (!m.empty()) {
    const ScoreMatrix &m_low = m[0], &m_middle = m[1], &m_high = m[2];
    Rng r1 = in.root.child("claim/saturation/" + high + "-" + middle), r2 = in.root.child("claim/saturation/" + middle + "-" + low);
    const auto late = bootstrap_difference_ci(m_high, m_middle, kIqm, r1, in.reps);
    const auto early = bootstrap_difference_ci(m_middle, m_low, kIqm, r2, in.reps);
    c.verdict = late.low > 0 ? "not reproduced"
                : (late.high >= 0 && late.width() <= 0.2 && early.low > 0) ? "reproduced"
                                                                           : "inconclusive";
    c.evidence = "IQM(" + high + ") − IQM(" + middle + ") = " + fmt_ci(late) + "; IQM(" + middle + ") − IQM(" + low +
                 ") = " + fmt_ci(early) + ".";
  }
  return c;
}

// Recall and accuracy rise along stage 2: the last third of each log against its first third.
ClaimCheck filter_rises(const ClaimSpec& s, const ClaimInputs& in) {
  ClaimCheck c;
  c.data = "online DSP runs with filter logs (DIR/cells/<config_hash>.filter.csv, at least 3 points) on NeedlePick, "
           "GauzeRetrieve and BiPegTransfer";
  c.test = "Per run, mean of the last third of the log − mean of the first third; mean over runs within each "
           "cell, 95 % stratified-bootstrap CI over the cells. Reproduced when the CIs of recall and accuracy both lie "
           "above 0; not reproduced when either lies below 0.";
  StrataScores recall_rise, accuracy_rise;
  std::set<std::string> tasks_with_logs;
  for (const auto& r : in.results) {
    const auto it = in.logs.find(r.config_hash);
    if (r.method != s.method || r.mode != s.mode || it == in.logs.end() || it->second.size() < 3) continue;
    if (std::find(s.tasks.begin(), s.tasks.end(), r.task) == s.tasks.end()) continue;
    const auto& log = it->second;
    const size_t third = log.size() / 3;
    auto avg = [&](size_t from, size_t to, bool recall) {
      double sum = 0;
      int n = 0;
      for (size_t i = from; i < to; ++i) {
        const double v = recall ? log[i].recall : log[i].accuracy;
        if (std::isfinite(v)) sum += v, ++n;
      }
      return n ? sum / n : NAN;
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
  const std::string of_tasks = std::to_string(tasks_with_logs.size()) + " of " + std::to_string(s.tasks.size());
  if (tasks_with_logs.size() < s.tasks.size()) {
    c.verdict = "inconclusive: " + of_tasks + " tasks run";
    c.evidence = "filter logs found on " + std::to_string(tasks_with_logs.size()) + " of the figure's " +
                 std::to_string(s.tasks.size()) + " tasks";
  } else if (mr.empty() || ma.empty()) {
    c.verdict = "inconclusive";
    c.evidence = "the logged cells share no seed";
  } else {
    Rng r1 = in.root.child("claim/filter/recall"), r2 = in.root.child("claim/filter/accuracy");
    const auto er = bootstrap_ci(mr, kMean, r1, in.reps), ea = bootstrap_ci(ma, kMean, r2, in.reps);
    c.verdict = (er.low > 0 && ea.low > 0) ? "reproduced" : (er.high < 0 || ea.high < 0) ? "not reproduced" : "inconclusive";
    c.evidence = "mean rise of recall " + fmt_ci(er, 3) + ", of accuracy " + fmt_ci(ea, 3) + ", over " +
                 std::to_string(mr.tasks()) + " cells × " + std::to_string(mr.runs()) + " runs.";
  }
  return c;
}

}  // namespace dspbench::report::claim_rules
