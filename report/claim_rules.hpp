// What the claim checks share (report/claims.cpp, claims_clean.cpp): number formats, the cells a
// claim needs and which of them ran, the verdict rules. Internal to report/.
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "core/number_text.hpp"
#include "report/claims.hpp"

namespace dspbench::report::claim_rules {

inline std::string fmt_ci(const IntervalEstimate& e, int digits = 2) {
  return text::fixed(e.point, digits) + " [" + text::fixed(e.low, digits) + ", " + text::fixed(e.high, digits) + "]";
}
// A relative gain as a percentage; a replicate whose baseline mean is 0 is unbounded.
constexpr double kUnbounded = 1e9;
inline std::string pct(double g) { return g >= kUnbounded / 2 ? "+inf %" : (g >= 0 ? "+" : "") + text::fixed(100 * g, 1) + " %"; }
inline std::string pct_ci(const IntervalEstimate& e) { return pct(e.point) + " [" + pct(e.low) + ", " + pct(e.high) + "]"; }

inline const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };
inline const Statistic kMean = [](const ScoreMatrix& m) { return mean(m); };

// Scores of the rows passing `pick`, by stratum (any string) then seed.
template <class Pick, class Stratum>
StrataScores collect(const std::vector<ResultRecord>& results, Pick pick, Stratum stratum) {
  StrataScores out;
  for (const auto& r : results)
    if (pick(r)) out[stratum(r)][r.seed] = r.success_rate;
  return out;
}

// The claim's own method at its mix, mode and threshold (the threshold its noise gets).
inline bool own_row(const ClaimSpec& s, const ResultRecord& r) {
  return r.method == s.method && r.clean == s.clean && r.perturbed == s.perturbed && r.mode == s.mode &&
         r.threshold == s.threshold.of(r.noise);
}

// The strata a claim needs, grouped by task; what of them every method ran.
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
  // When the run set is incomplete: `c` says so (verdict and evidence) and the claim is not judged.
  bool leaves_unjudged(ClaimCheck& c) const {
    if (complete()) return false;
    c.verdict = incomplete_verdict();
    c.evidence = "The run set " + shortfall();
    return true;
  }
};
using ExpectedStrata = std::vector<std::pair<std::string, std::vector<std::string>>>;  // task → its strata
Coverage coverage(const ExpectedStrata& expected, const std::vector<const StrataScores*>& methods);
// task/noise for every declared task × noise the task defines.
ExpectedStrata task_noise_strata(const ClaimSpec& s);
// One stratum per declared task: the methods' matrices over them, or empty with `c`'s verdict
// and evidence saying why (a task missing, or no seed in common).
std::vector<ScoreMatrix> per_task_matrices(const ClaimSpec& s, const std::vector<const StrataScores*>& methods, ClaimCheck& c);

// Reproduced: the CI covers the claimed gain and excludes no gain; not reproduced: it excludes
// the claimed gain; inconclusive: it covers both.
std::string relative_verdict(const IntervalEstimate& ci, double claimed, std::string& why);
inline std::string difference_verdict(const IntervalEstimate& ci) {
  return ci.low > 0 ? "reproduced" : (ci.high < 0 ? "not reproduced" : "inconclusive");
}

// The checks of claims on clean data and on the filter (claims_clean.cpp).
ClaimCheck beats_baseline(const ClaimSpec& s, const ClaimInputs& in);
ClaimCheck dex_gain(const ClaimSpec& s, const ClaimInputs& in);
ClaimCheck online_beats_offline(const ClaimSpec& s, const ClaimInputs& in);
ClaimCheck saturation(const ClaimSpec& s, const ClaimInputs& in);
ClaimCheck filter_rises(const ClaimSpec& s, const ClaimInputs& in);

}  // namespace dspbench::report::claim_rules
