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

}  // namespace

std::vector<std::string> artefacts_of(const ResultRecord& r, const std::vector<TableSpec>& tables) {
  std::vector<const TableSpec*> ordered;
  for (const auto& t : tables)
    if (t.paper_table) ordered.push_back(&t);
  for (const auto& t : tables)
    if (!t.paper_table) ordered.push_back(&t);
  std::vector<std::string> out;
  for (const TableSpec* table : ordered) {
    const TableSpec& t = *table;
    for (const auto& c : t.cells) {
      // demo_counts has aggregate cells only: a task's row belongs to an aggregate naming it
      const bool listed = c.tasks.empty() ? r.task == c.task : std::find(c.tasks.begin(), c.tasks.end(), r.task) != c.tasks.end();
      if (listed && cell_matches(c, r, r.task)) {
        out.push_back(t.name);
        break;
      }
    }
  }
  if (out.empty()) out.push_back("other");
  return out;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  std::vector<size_t> order(p.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.size());
  double running = 0;
  for (size_t rank = 0; rank < order.size(); ++rank) {
    running = std::max(running, std::min(1.0, static_cast<double>(order.size() - rank) * p[order[rank]]));
    out[order[rank]] = running;
  }
  return out;
}

std::vector<double> bh_adjust(const std::vector<double>& p) {
  std::vector<size_t> order(p.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.size());
  double running = 1.0;
  for (size_t rank = order.size(); rank-- > 0;) {
    running = std::min(running, static_cast<double>(order.size()) / static_cast<double>(rank + 1) * p[order[rank]]);
    out[order[rank]] = std::min(1.0, running);
  }
  return out;
}

namespace {
struct GateResult {
  std::vector<ArtefactVerdict> artefacts;
  std::vector<double> cell_p;  // per input cell; 1 for a cell missing on one side
};

// One loop of within-cell permutations serves every artefact and every cell: under "same
// distribution" the runs of a cell are exchangeable between the two sides, so each statistic's
// permutation p-value is exact, and sharing the draws keeps the cost at one pass per permutation.
GateResult run_gate(const std::vector<CellRuns>& cells, const CompareOptions& o) {
  DSP_DEMAND(o.permutations > 0, "compare: permutations must be positive");
  DSP_DEMAND(o.alpha > 0 && o.alpha < 1, "compare: alpha must be in (0, 1), got " << o.alpha);
  struct Prepared {
    std::vector<double> pool;
    size_t nb = 0, nd = 0;
    double total = 0, observed = 0;
  };
  std::vector<Prepared> prep(cells.size());
  std::map<std::string, std::vector<size_t>> members;
  for (size_t i = 0; i < cells.size(); ++i) {
    const auto& c = cells[i];
    Prepared& p = prep[i];
    p.nb = c.baseline.size();
    p.nd = c.candidate.size();
    if (!p.nb || !p.nd) continue;
    // A tolerated drop `margin` is tested by shifting the candidate up by it (a shift model).
    double sb = 0, sd = 0;
    for (double v : c.baseline) p.pool.push_back(v), sb += v;
    for (double v : c.candidate) p.pool.push_back(v + o.margin), sd += v + o.margin;
    p.total = sb + sd;
    p.observed = sd / p.nd - sb / p.nb;
    for (const auto& a : c.artefacts) members[a].push_back(i);
  }
  std::vector<std::string> names;
  std::vector<double> observed;
  for (const auto& [a, idx] : members) {
    names.push_back(a);
    double s = 0;
    for (size_t i : idx) s += prep[i].observed;
    observed.push_back(s / idx.size());
  }
  // Ties count against the candidate (<=), so a p-value is never too small.
  constexpr double kTie = 1e-12;
  std::vector<size_t> below_art(names.size(), 0), below_cell(cells.size(), 0);
  std::vector<double> d(cells.size(), 0.0);
  Rng rng(derive_seed(o.seed, "compare/permutations"));
  for (size_t r = 0; r < o.permutations; ++r) {
    for (size_t i = 0; i < prep.size(); ++i) {
      Prepared& p = prep[i];
      if (p.pool.empty()) continue;
      const size_t n = p.pool.size();
      double sd = 0;
      for (size_t k = 0; k < p.nd; ++k) {  // partial Fisher–Yates: a uniform subset of size nd
        std::swap(p.pool[k], p.pool[k + rng.below(n - k)]);
        sd += p.pool[k];
      }
      d[i] = sd / p.nd - (p.total - sd) / p.nb;
      below_cell[i] += d[i] <= p.observed + kTie;
    }
    size_t a = 0;
    for (const auto& [name, idx] : members) {
      double s = 0;
      for (size_t i : idx) s += d[i];
      below_art[a] += s / idx.size() <= observed[a] + kTie;
      ++a;
    }
  }
  GateResult out;
  const double denom = static_cast<double>(o.permutations) + 1.0;
  std::vector<double> p;
  size_t a = 0;
  for (const auto& [name, idx] : members) {
    ArtefactVerdict v;
    v.artefact = name;
    v.cells = static_cast<int>(idx.size());
    double sb = 0, sd = 0;
    for (size_t i : idx) {
      double b = 0, c = 0;
      for (double x : cells[i].baseline) b += x;
      for (double x : cells[i].candidate) c += x;
      sb += b / cells[i].baseline.size();
      sd += c / cells[i].candidate.size();
    }
    v.baseline_mean = sb / idx.size();
    v.candidate_mean = sd / idx.size();
    v.difference = v.candidate_mean - v.baseline_mean;
    v.p = (1.0 + static_cast<double>(below_art[a])) / denom;
    p.push_back(v.p);
    out.artefacts.push_back(v);
    ++a;
  }
  const auto adjusted = holm_adjust(p);
  for (size_t i = 0; i < out.artefacts.size(); ++i) {
    out.artefacts[i].p_holm = adjusted[i];
    out.artefacts[i].regression = adjusted[i] <= o.alpha;
  }
  out.cell_p.assign(cells.size(), 1.0);
  for (size_t i = 0; i < cells.size(); ++i)
    if (!prep[i].pool.empty()) out.cell_p[i] = (1.0 + static_cast<double>(below_cell[i])) / denom;
  return out;
}

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };

ResultRecord record_of(const Key& k) {
  ResultRecord r;
  r.task = k.task;
  r.method = k.method;
  r.noise = k.noise;
  r.threshold = k.threshold;
  r.mode = k.mode;
  r.clean = k.clean;
  r.perturbed = k.perturbed;
  return r;
}
}  // namespace

std::vector<ArtefactVerdict> artefact_gate(const std::vector<CellRuns>& cells, const CompareOptions& options) {
  return run_gate(cells, options).artefacts;
}

std::vector<SpeedComparison> compare_benchmarks(const std::string& baseline_json, const std::string& candidate_json,
                                                double tolerance) {
  auto load = [](const std::string& path) {
    DSP_DEMAND(file_exists(path), "cannot read benchmark results '" << path << "': no such file");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(path));
    } catch (const nlohmann::json::exception& e) {
      DSP_FAIL("cannot read benchmark results '" << path << "': " << e.what());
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
  const Cells base = group(read_results(baseline_dir + "/results.csv", options.names));
  const Cells cand = group(read_results(candidate_dir + "/results.csv", options.names));
  DSP_DEMAND(!base.empty(), "baseline '" << baseline_dir << "/results.csv' has no result rows");
  Comparison out;
  out.alpha = options.alpha;
  const Rng root(options.seed);
  std::set<Key> keys;
  for (const auto& [k, v] : base) keys.insert(k);
  for (const auto& [k, v] : cand) keys.insert(k);
  std::vector<CellRuns> runs;
  for (const Key& k : keys) {
    CellComparison c;
    CellRuns cr;
    cr.cell = c.cell = k.label();
    cr.artefacts = artefacts_of(record_of(k), options.tables);
    c.artefact = cr.artefacts.front();
    const auto b = base.find(k);
    const auto d = cand.find(k);
    if (d == cand.end()) {
      c.baseline_runs = static_cast<int>(b->second.size());
      c.status = "missing in candidate";
      c.regression = true;  // a lost cell (and so a lost artefact) is a regression
    } else if (b == base.end()) {
      c.candidate_runs = static_cast<int>(d->second.size());
      c.status = "new in candidate";
    } else {
      cr.baseline = values(b->second);
      cr.candidate = values(d->second);
      c.baseline_runs = static_cast<int>(cr.baseline.size());
      c.candidate_runs = static_cast<int>(cr.candidate.size());
      const ScoreMatrix bm = ScoreMatrix::from_task_columns({cr.baseline}, {k.task});
      const ScoreMatrix dm = ScoreMatrix::from_task_columns({cr.candidate}, {k.task});
      c.baseline_iqm = iqm(bm);
      c.candidate_iqm = iqm(dm);
      Rng rng = root.child(c.cell);
      Rng diff_rng = rng.child("difference"), poi_rng = rng.child("improvement");
      c.difference = bootstrap_difference_ci(dm, bm, kIqm, diff_rng, options.reps, options.confidence);
      c.improvement = probability_of_improvement_ci(dm, bm, poi_rng, 2000, options.confidence);
    }
    out.cells.push_back(c);
    runs.push_back(std::move(cr));
  }
  const GateResult gate = run_gate(runs, options);
  out.artefacts = gate.artefacts;
  // Per-cell p-values, BH-adjusted over the cells both sides have: information, not the decision.
  std::vector<double> p;
  std::vector<size_t> where;
  for (size_t i = 0; i < runs.size(); ++i)
    if (!runs[i].baseline.empty() && !runs[i].candidate.empty()) {
      p.push_back(gate.cell_p[i]);
      where.push_back(i);
    }
  const auto q = bh_adjust(p);
  for (size_t j = 0; j < where.size(); ++j) {
    CellComparison& c = out.cells[where[j]];
    c.p = p[j];
    c.q = q[j];
    c.status = c.q <= options.alpha ? "lower" : c.difference.low > 0 ? "higher" : "unchanged";
  }
  std::string bb = options.baseline_bench, cb = options.candidate_bench;
  if (bb.empty() && file_exists(baseline_dir + "/micro.json")) bb = baseline_dir + "/micro.json";
  if (cb.empty() && file_exists(candidate_dir + "/micro.json")) cb = candidate_dir + "/micro.json";
  if (!bb.empty() && !cb.empty()) out.speed = compare_benchmarks(bb, cb, options.speed_tolerance);
  else out.speed_note = "speed not compared: no Google Benchmark JSON (DIR/micro.json or --baseline-bench/--candidate-bench)";
  for (const auto& a : out.artefacts) out.regressions += a.regression;
  for (const auto& c : out.cells) out.regressions += c.regression;
  for (const auto& s : out.speed) out.regressions += s.regression;
  return out;
}

std::string comparison_text(const Comparison& c) {
  std::ostringstream out;
  char line[1024];
  out << "Artefacts (the decision): mean over the artefact's cells of the change in mean success rate; one-sided "
         "permutation p for a drop, Holm-adjusted across "
      << c.artefacts.size() << " artefact(s); regression when p_holm <= " << c.alpha << "\n";
  for (const auto& a : c.artefacts) {
    std::snprintf(line, sizeof line, "%-12s %-11s %d cells: mean %.3f -> %.3f, diff %+.3f, p %.4f, p_holm %.4f\n",
                  a.artefact.c_str(), a.regression ? "regression" : "ok", a.cells, a.baseline_mean, a.candidate_mean,
                  a.difference, a.p, a.p_holm);
    out << line;
  }
  out << "Cells (information only; a cell missing in the candidate is a regression): IQM change with a bootstrap CI, "
         "P(improve), one-sided permutation p and Benjamini-Hochberg q over the cells\n";
  for (const auto& x : c.cells) {
    if (x.status == "missing in candidate" || x.status == "new in candidate") {
      std::snprintf(line, sizeof line, "%-12s %-11s %s: %s\n", x.artefact.c_str(), x.regression ? "regression" : "",
                    x.cell.c_str(), x.status.c_str());
    } else {
      std::snprintf(line, sizeof line,
                    "%-12s %-11s %s: IQM %.3f -> %.3f (n=%d/%d), diff %+.3f [%+.3f, %+.3f], P(improve) %.2f [%.2f, %.2f], "
                    "p %.3f q %.3f\n",
                    x.artefact.c_str(), x.status.c_str(), x.cell.c_str(), x.baseline_iqm, x.candidate_iqm,
                    x.baseline_runs, x.candidate_runs, x.difference.point, x.difference.low, x.difference.high,
                    x.improvement.point, x.improvement.low, x.improvement.high, x.p, x.q);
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
  j["alpha"] = c.alpha;
  j["artefacts"] = nlohmann::ordered_json::array();
  for (const auto& a : c.artefacts)
    j["artefacts"].push_back({{"artefact", a.artefact},
                              {"cells", a.cells},
                              {"regression", a.regression},
                              {"baseline_mean", a.baseline_mean},
                              {"candidate_mean", a.candidate_mean},
                              {"difference", a.difference},
                              {"p", a.p},
                              {"p_holm", a.p_holm}});
  j["cells"] = nlohmann::ordered_json::array();
  for (const auto& x : c.cells)
    j["cells"].push_back({{"artefact", x.artefact},
                          {"cell", x.cell},
                          {"status", x.status},
                          {"regression", x.regression},
                          {"baseline_runs", x.baseline_runs},
                          {"candidate_runs", x.candidate_runs},
                          {"baseline_iqm", x.baseline_iqm},
                          {"candidate_iqm", x.candidate_iqm},
                          {"difference", x.difference.point},
                          {"difference_ci", {x.difference.low, x.difference.high}},
                          {"probability_of_improvement", x.improvement.point},
                          {"probability_of_improvement_ci", {x.improvement.low, x.improvement.high}},
                          {"p", x.p},
                          {"q", x.q}});
  j["speed"] = nlohmann::ordered_json::array();
  for (const auto& s : c.speed)
    j["speed"].push_back({{"name", s.name}, {"baseline", s.baseline}, {"candidate", s.candidate}, {"unit", s.unit},
                          {"ratio", s.ratio}, {"regression", s.regression}});
  if (!c.speed_note.empty()) j["speed_note"] = c.speed_note;
  return j.dump(2) + "\n";
}

}  // namespace dspbench::report
