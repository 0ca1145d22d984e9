#include "report/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

namespace {
struct Key {
  std::string task, method, noise, threshold, mode;
  int clean = 0, perturbed = 0;
  auto tie() const { return std::tie(task, method, clean, perturbed, noise, threshold, mode); }
  bool operator<(const Key& o) const { return tie() < o.tie(); }
  std::string label() const {
    return "task=" + task + " method=" + method + " clean=" + std::to_string(clean) +
           " perturbed=" + std::to_string(perturbed) + " noise=" + noise + " threshold=" + threshold + " mode=" + mode;
  }
};
using Cells = std::map<Key, std::map<uint64_t, double>>;  // cell → seed → score

Cells group(const std::vector<ResultRecord>& results) {
  Cells out;
  for (const auto& r : results) out[{r.task, r.method, r.noise, r.threshold, r.mode, r.clean, r.perturbed}][r.seed] = r.success_rate;
  return out;
}

std::vector<double> values(const std::map<uint64_t, double>& by_seed) {
  std::vector<double> v;
  for (const auto& [s, x] : by_seed) v.push_back(x);
  return v;
}

std::string artefact_of(const Key& k) {
  static const std::vector<TableSpec> tables = [] {
    auto t = paper_tables();
    t.push_back(needle_reach_table());
    return t;
  }();
  ResultRecord r;
  r.task = k.task;
  r.method = k.method;
  r.noise = k.noise;
  r.threshold = k.threshold;
  r.mode = k.mode;
  r.clean = k.clean;
  r.perturbed = k.perturbed;
  for (const auto& t : tables)
    for (const auto& c : t.cells)
      if (c.tasks.empty() && cell_matches(c, r, c.task)) return t.name;
  return "results";
}

void judge(CellComparison& c, double margin) {
  if (c.difference.high < -margin) {
    c.status = "regression";
    c.regression = true;
  } else if (c.difference.low > margin) {
    c.status = "improvement";
  } else {
    c.status = "unchanged";
  }
}

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };
}  // namespace

std::vector<SpeedComparison> compare_benchmarks(const std::string& baseline_json, const std::string& candidate_json,
                                                double tolerance) {
  auto load = [](const std::string& path) {
    DSP_DEMAND(file_exists(path), "cannot read benchmark results '" << path << "': no such file");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(path));
    } catch (const nlohmann::json::exception& e) {
      DSP_DEMAND(false, "cannot read benchmark results '" << path << "': " << e.what());
    }
    DSP_DEMAND(j.contains("benchmarks") && j["benchmarks"].is_array(),
               "cannot read benchmark results '" << path << "': no 'benchmarks' array (run with --benchmark_format=json)");
    // name → (times of the repetitions, unit); the fastest repetition is compared, since load
    // on the machine only ever adds time.
    std::map<std::string, std::pair<std::vector<double>, std::string>> out;
    for (const auto& b : j["benchmarks"]) {
      if (b.value("run_type", "iteration") == "aggregate") continue;
      const std::string name = b.value("run_name", b.value("name", ""));
      auto& e = out[name];
      e.first.push_back(b.value("real_time", 0.0));
      e.second = b.value("time_unit", "ns");
    }
    return out;
  };
  const auto base = load(baseline_json);
  const auto cand = load(candidate_json);
  std::vector<SpeedComparison> out;
  for (const auto& [name, b] : base) {
    const auto it = cand.find(name);
    if (it == cand.end()) continue;
    auto fastest = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
    SpeedComparison s;
    s.name = name;
    s.baseline = fastest(b.first);
    s.candidate = fastest(it->second.first);
    s.unit = b.second;
    DSP_DEMAND(it->second.second == b.second, "benchmark '" << name << "' is timed in " << b.second << " in "
                                                            << baseline_json << " but in " << it->second.second << " in "
                                                            << candidate_json);
    s.ratio = s.baseline > 0 ? s.candidate / s.baseline : 1.0;
    s.regression = s.ratio > 1.0 + tolerance;
    out.push_back(s);
  }
  return out;
}

Comparison compare_results(const std::string& baseline_dir, const std::string& candidate_dir,
                           const CompareOptions& options) {
  const Cells base = group(read_results(baseline_dir + "/results.csv"));
  const Cells cand = group(read_results(candidate_dir + "/results.csv"));
  DSP_DEMAND(!base.empty(), "baseline '" << baseline_dir << "/results.csv' has no result rows");
  Comparison out;
  const Rng root(options.seed);
  // artefact → cells present on both sides with one common run count (for the aggregate row)
  std::map<std::string, std::vector<std::pair<std::vector<double>, std::vector<double>>>> per_artefact;
  std::set<Key> keys;
  for (const auto& [k, v] : base) keys.insert(k);
  for (const auto& [k, v] : cand) keys.insert(k);
  for (const Key& k : keys) {
    CellComparison c;
    c.artefact = artefact_of(k);
    c.cell = k.label();
    const auto b = base.find(k);
    const auto d = cand.find(k);
    if (d == cand.end()) {
      c.baseline_runs = static_cast<int>(b->second.size());
      c.status = "missing in candidate";
      c.regression = true;  // an artefact lost is a regression
    } else if (b == base.end()) {
      c.candidate_runs = static_cast<int>(d->second.size());
      c.status = "new in candidate";
    } else {
      const auto bv = values(b->second), dv = values(d->second);
      c.baseline_runs = static_cast<int>(bv.size());
      c.candidate_runs = static_cast<int>(dv.size());
      const ScoreMatrix bm = ScoreMatrix::from_task_columns({bv}, {k.task});
      const ScoreMatrix dm = ScoreMatrix::from_task_columns({dv}, {k.task});
      c.baseline_iqm = iqm(bm);
      c.candidate_iqm = iqm(dm);
      Rng rng = root.child(c.cell);
      Rng diff_rng = rng.child("difference"), poi_rng = rng.child("improvement");
      c.difference = bootstrap_difference_ci(dm, bm, kIqm, diff_rng, options.reps, options.confidence);
      c.improvement = probability_of_improvement_ci(dm, bm, poi_rng, 2000, options.confidence);
      judge(c, options.margin);
      per_artefact[c.artefact].push_back({bv, dv});
    }
    out.cells.push_back(c);
  }
  // One aggregate row per artefact: its cells as tasks (runs resampled within each cell).
  for (const auto& [artefact, pairs] : per_artefact) {
    if (pairs.size() < 2) continue;
    bool rectangular = true;
    for (const auto& p : pairs)
      rectangular = rectangular && p.first.size() == pairs[0].first.size() && p.second.size() == pairs[0].second.size();
    CellComparison c;
    c.artefact = artefact;
    c.cell = "aggregate";
    c.tasks = static_cast<int>(pairs.size());
    if (!rectangular) {
      c.status = "not aggregated: cells differ in run count";
      out.cells.push_back(c);
      continue;
    }
    std::vector<std::vector<double>> bc, dc;
    for (const auto& p : pairs) {
      bc.push_back(p.first);
      dc.push_back(p.second);
    }
    const ScoreMatrix bm = ScoreMatrix::from_task_columns(bc), dm = ScoreMatrix::from_task_columns(dc);
    c.baseline_runs = static_cast<int>(bm.runs());
    c.candidate_runs = static_cast<int>(dm.runs());
    c.baseline_iqm = iqm(bm);
    c.candidate_iqm = iqm(dm);
    Rng rng = root.child("aggregate/" + artefact);
    Rng diff_rng = rng.child("difference"), poi_rng = rng.child("improvement");
    c.difference = bootstrap_difference_ci(dm, bm, kIqm, diff_rng, options.reps, options.confidence);
    c.improvement = probability_of_improvement_ci(dm, bm, poi_rng, 2000, options.confidence);
    judge(c, options.margin);
    out.cells.push_back(c);
  }
  std::string bb = options.baseline_bench, cb = options.candidate_bench;
  if (bb.empty() && file_exists(baseline_dir + "/micro.json")) bb = baseline_dir + "/micro.json";
  if (cb.empty() && file_exists(candidate_dir + "/micro.json")) cb = candidate_dir + "/micro.json";
  if (!bb.empty() && !cb.empty()) out.speed = compare_benchmarks(bb, cb, options.speed_tolerance);
  else out.speed_note = "speed not compared: no Google Benchmark JSON (DIR/micro.json or --baseline-bench/--candidate-bench)";
  for (const auto& c : out.cells) out.regressions += c.regression;
  for (const auto& s : out.speed) out.regressions += s.regression;
  return out;
}

std::string comparison_text(const Comparison& c) {
  std::ostringstream out;
  char line[1024];
  for (const auto& x : c.cells) {
    if (x.status == "missing in candidate" || x.status == "new in candidate" || x.status.rfind("not aggregated", 0) == 0) {
      std::snprintf(line, sizeof line, "%-12s %-11s %s: %s\n", x.artefact.c_str(), "", x.cell.c_str(), x.status.c_str());
    } else {
      std::snprintf(line, sizeof line,
                    "%-12s %-11s %s: IQM %.3f -> %.3f (n=%d/%d), diff %+.3f [%+.3f, %+.3f], P(improve) %.2f [%.2f, %.2f]\n",
                    x.artefact.c_str(), x.status.c_str(), x.cell.c_str(), x.baseline_iqm, x.candidate_iqm,
                    x.baseline_runs, x.candidate_runs, x.difference.point, x.difference.low, x.difference.high,
                    x.improvement.point, x.improvement.low, x.improvement.high);
    }
    out << line;
  }
  for (const auto& s : c.speed) {
    std::snprintf(line, sizeof line, "speed        %-11s %s: %.1f -> %.1f %s (x%.2f)\n",
                  s.regression ? "regression" : "ok", s.name.c_str(), s.baseline, s.candidate, s.unit.c_str(), s.ratio);
    out << line;
  }
  if (!c.speed_note.empty()) out << c.speed_note << "\n";
  out << c.regressions << " regression(s)\n";
  return out.str();
}

std::string comparison_json(const Comparison& c) {
  nlohmann::ordered_json j;
  j["regressions"] = c.regressions;
  j["cells"] = nlohmann::ordered_json::array();
  for (const auto& x : c.cells)
    j["cells"].push_back({{"artefact", x.artefact},
                          {"cell", x.cell},
                          {"status", x.status},
                          {"regression", x.regression},
                          {"baseline_runs", x.baseline_runs},
                          {"candidate_runs", x.candidate_runs},
                          {"tasks", x.tasks},
                          {"baseline_iqm", x.baseline_iqm},
                          {"candidate_iqm", x.candidate_iqm},
                          {"difference", x.difference.point},
                          {"difference_ci", {x.difference.low, x.difference.high}},
                          {"probability_of_improvement", x.improvement.point},
                          {"probability_of_improvement_ci", {x.improvement.low, x.improvement.high}}});
  j["speed"] = nlohmann::ordered_json::array();
  for (const auto& s : c.speed)
    j["speed"].push_back({{"name", s.name}, {"baseline", s.baseline}, {"candidate", s.candidate}, {"unit", s.unit},
                          {"ratio", s.ratio}, {"regression", s.regression}});
  if (!c.speed_note.empty()) j["speed_note"] = c.speed_note;
  return j.dump(2) + "\n";
}

}  // namespace dspbench::report
