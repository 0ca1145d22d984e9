// Filter diagnoses and curves for the report tests: diagnosis bodies written by the method's own
// writer (dsp::FilterDiagnosis) from hand-chosen samples, so every number the report derives
// from them is known, and a results directory whose DSP rows list them in method_logs.
#pragma once

#include <array>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/dataset.hpp"
#include "core/file_format.hpp"
#include "dsp/filter_diagnosis.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report::testing {

// One window's samples (5 action dimensions, episodes of 4 steps, γ = 0.1):
//   D           two samples, δ 0.012 (log10 δ bin 13, away from bin edges), not droppable
//   D̃ clean     one at each episode step: step 0 δ 0.02; step 1 a jaw change, δ 0.5, dropped, its
//               squared error all in dimension 4 (0.5); step 2 a waypoint switch, δ 0.03; step 3 δ 0.04;
//               the three kept ones err 0.01 in dimensions 0 and 1
//   D̃ perturbed two, δ `perturbed_delta` and 1.2 × it, dropped when above γ
// so per window: 4 clean droppable scored, 1 dropped (the jaw change); AUROC 1 when the perturbed
// δ lie above every clean one (perturbed_delta > 0.5), 0 when below all (< 0.02 / 1.2).
inline std::string fake_diagnosis_csv(const std::vector<int>& steps, double perturbed_delta) {
  dsp::FilterDiagnosis d;
  d.start(5, 4);
  const std::array<float, 5> small = {0.01f, 0.01f, 0, 0, 0}, jaw = {0, 0, 0, 0, 0.5f}, none = {0, 0, 0, 0, 0};
  for (int step : steps) {
    d.add_threshold(0.1);
    for (int i = 0; i < 2; ++i) d.add({0.012, false, false, true, false, i, 0, none.data()});
    d.add({0.02, true, false, false, false, 0, 0, small.data()});
    d.add({0.5, true, true, false, false, 1, kJawChange, jaw.data()});
    d.add({0.03, true, false, false, false, 2, kWaypointSwitch, small.data()});
    d.add({0.04, true, false, false, false, 3, 0, small.data()});
    for (double delta : {perturbed_delta, 1.2 * perturbed_delta})
      d.add({delta, true, delta > 0.1, false, true, 1, 0, none.data()});
    d.close(step);
  }
  return d.csv();
}

inline std::string diagnosis_path(const std::string& dir, const std::string& hash) {
  return dir + "/cells/" + hash + dsp::kDiagnosisSuffix;
}
inline void write_fake_diagnosis(const std::string& dir, const std::string& hash, const std::string& body) {
  file_format::write_sealed(diagnosis_path(dir, hash), "filter_diagnosis", body);
}

// A curve file (cells/<hash>.curve.csv) with these (step, success rate) checkpoints of 50 episodes.
inline void write_fake_curve(const std::string& dir, const std::string& hash, const std::vector<std::pair<int, double>>& points) {
  std::ostringstream c;
  c << "step,episodes,successes,success_rate,mean_return,non_finite_episodes,non_finite_action_step\n";
  for (const auto& p : points) c << p.first << ",50," << static_cast<int>(p.second * 50 + 0.5) << "," << p.second << ",-10.0,0,\n";
  file_format::write_sealed(dir + "/cells/" + hash + ".curve.csv", "curve", c.str());
}

// NeedlePick (25,25) Gaussian, seeds 1-3: Perturbed (dp) scoring 0.4 and DSP (mean, online)
// scoring 0.5, 0.6, 0.7 at the end with curves peaking at 0.8, 0.9, 1.0 (best checkpoints: IQM of
// 3 = their mean, 0.90); DP has no curves. Every DSP row lists its diagnosis (two windows, steps
// 10 and 20; seed 2's perturbed samples sit below every clean one). `with_curves` false: none.
inline void write_diagnosed_results(const std::string& dir, bool with_curves = true) {
  std::ostringstream out;
  out << "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,eval_episodes,config_hash,profile,"
         "method_logs\n";
  for (int seed = 1; seed <= 3; ++seed) {
    FakeRow dp{"NeedlePick", "dp", "gaussian", "none", "none", 25, 25, static_cast<uint64_t>(seed), 0.4};
    out << "NeedlePick,dp,25,25,gaussian,none,none," << seed << ",0.4,ok,50," << hash_of(dp) << ",fake,\n";
    FakeRow dsp{"NeedlePick", "dsp", "gaussian", "mean", "online", 25, 25, static_cast<uint64_t>(seed), 0.4 + 0.1 * seed};
    const std::string h = hash_of(dsp);
    out << "NeedlePick,dsp,25,25,gaussian,mean,online," << seed << "," << dsp.score << ",ok,50," << h
        << ",fake,.diagnosis.csv=filter_diagnosis\n";
    write_fake_filter_log(dir, h);
    write_fake_diagnosis(dir, h, fake_diagnosis_csv({10, 20}, seed == 2 ? 0.01 : 0.6));
    if (with_curves) write_fake_curve(dir, h, {{10, 0.2}, {20, 0.7 + 0.1 * seed}, {30, dsp.score}});
  }
  file_format::write_sealed(dir + "/results.csv", "results", out.str());
}

}  // namespace dspbench::report::testing
