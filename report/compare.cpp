#include "report/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/csv_fields.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

namespace {
// Every axis of a cell but the seed: a set holding both readings of a filter (filter_clean) keeps
// them apart instead of pairing one's seeds with the other's.
struct Key {
  std::string task, method, noise, threshold, mode;
  int clean = 0, perturbed = 0;
  bool filter_clean = false;
  auto tie() const { return std::tie(task, method, clean, perturbed, noise, threshold, mode, filter_clean); }
  bool operator<(const Key& o) const { return tie() < o.tie(); }
  std::string label() const {
    return "task=" + task + " method=" + method + " clean=" + std::to_string(clean) +
           " perturbed=" + std::to_string(perturbed) + " noise=" + noise + " threshold=" + threshold + " mode=" + mode +
           (filter_clean ? " filter_clean=true" : "");  // the default reading keeps the label (and its streams)
  }
};
using Cells = std::map<Key, std::map<uint64_t, double>>;  // cell → seed → score

Cells group(const std::vector<ResultRecord>& results) {
  Cells out;
  for (const auto& r : results)
    out[{r.task, r.method, r.noise, r.threshold, r.mode, r.clean, r.perturbed, r.filter_clean}][r.seed] = r.success_rate;
  return out;
}

// The profile.* columns that decide a row's numbers, column → the values a results file holds:
// all but the seeds and eval_every (success along training leaves the final row unchanged) and
// the name (nightly's schedule is the reference set's under another name).
std::map<std::string, std::set<std::string>> schedule_of(const std::string& path) {
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = csv_fields(line);
  std::vector<size_t> columns;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind("profile.", 0) == 0 && names[i] != "profile.seeds" && names[i] != "profile.eval_every") columns.push_back(i);
  std::map<std::string, std::set<std::string>> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> values = csv_fields(line);
    for (size_t i : columns)
      if (i < values.size()) out[names[i]].insert(values[i]);
  }
  return out;
}

std::string joined(const std::set<std::string>& values) {
  std::string out;
  for (const auto& v : values) out += (out.empty() ? "" : ", ") + v;
  return out;
}

// Refuses two sides (or one side) whose rows ran different schedules: a smoke run against a
// 24k-step baseline reads as "0 regressions" or as a regression that is only the schedule.
void demand_one_schedule(const std::string& baseline_dir, const std::string& candidate_dir,
                         const std::vector<ResultRecord>& base, const std::vector<ResultRecord>& cand) {
  const auto b = schedule_of(baseline_dir + "/results.csv"), c = schedule_of(candidate_dir + "/results.csv");
  for (const auto& side : {std::make_pair(&b, &baseline_dir), std::make_pair(&c, &candidate_dir)})
    for (const auto& entry : *side.first) {
      const std::string column = entry.first, values = joined(entry.second);
      DSP_DEMAND(entry.second.size() == 1, "compare: '" << *side.second << "/results.csv' mixes profiles: " << column
                                                        << " is " << values << " in different rows");
    }
  const std::string base_name = base.empty() ? "" : base.front().profile, cand_name = cand.empty() ? "" : cand.front().profile;
  for (const auto& entry : b) {
    const auto other = c.find(entry.first);
    if (other == c.end()) continue;  // a file without the column (written before it existed)
    const std::string column = entry.first, base_value = joined(entry.second), cand_value = joined(other->second);
    DSP_DEMAND(base_value == cand_value,
               "compare: the baseline (profile '" << base_name << "') and the candidate (profile '" << cand_name
                                                  << "') ran different schedules: " << column << " is " << base_value
                                                  << " in " << baseline_dir << "/results.csv and " << cand_value << " in "
                                                  << candidate_dir << "/results.csv; compare runs of one profile");
  }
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
  r.filter_clean = k.filter_clean;
  return r;
}
}  // namespace

std::vector<ArtefactVerdict> artefact_gate(const std::vector<CellRuns>& cells, const CompareOptions& options) {
  return run_gate(cells, options).artefacts;
}

namespace {
// A benchmark's repetitions in one Google Benchmark JSON file.
struct Timings {
  std::vector<double> times;  // real_time of each repetition
  std::string unit = "ns";
  std::string error;          // error_message of a repetition that errored (error_occurred)
};

// name → timings; every field is type-checked, naming the file and the benchmark.
std::map<std::string, Timings> read_benchmarks(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read benchmark results '" << path << "': no such file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    DSP_FAIL("cannot read benchmark results '" << path << "': " << e.what());
  }
  DSP_DEMAND(j.is_object() && j.contains("benchmarks") && j["benchmarks"].is_array(),
             "cannot read benchmark results '" << path << "': no 'benchmarks' array (run with --benchmark_format=json)");
  std::map<std::string, Timings> out;
  size_t index = 0;
  for (const auto& b : j["benchmarks"]) {
    const std::string at = "'" + path + "': benchmarks[" + std::to_string(index++) + "]";
    DSP_DEMAND(b.is_object(), at << " is " << b.type_name() << ", not an object");
    auto text_of = [&](const char* key, const std::string& fallback) {
      if (!b.contains(key)) return fallback;
      DSP_DEMAND(b[key].is_string(), at << ": '" << key << "' must be a string, got " << b[key].type_name());
      return b[key].get<std::string>();
    };
    if (text_of("run_type", "iteration") == "aggregate") continue;
    const std::string name = text_of("run_name", text_of("name", ""));
    DSP_DEMAND(!name.empty(), at << " has no 'name'");
    Timings& t = out[name];
    t.unit = text_of("time_unit", "ns");
    if (b.contains("error_occurred")) {
      DSP_DEMAND(b["error_occurred"].is_boolean(), at << " ('" << name << "'): 'error_occurred' must be true or false, got "
                                                      << b["error_occurred"].type_name());
      if (b["error_occurred"].get<bool>()) t.error = text_of("error_message", "no message");
    }
    if (!t.error.empty() && !b.contains("real_time")) {
      t.times.push_back(0);  // an errored run need not say how long it took
      continue;
    }
    DSP_DEMAND(b.contains("real_time") && b["real_time"].is_number(),
               at << " ('" << name << "'): 'real_time' must be a number, got "
                  << (b.contains("real_time") ? b["real_time"].type_name() : "nothing"));
    t.times.push_back(b["real_time"].get<double>());
  }
  return out;
}
}  // namespace

std::vector<SpeedComparison> compare_benchmarks(const std::string& baseline_json, const std::string& candidate_json,
                                                double tolerance) {
  const auto base = read_benchmarks(baseline_json);
  const auto cand = read_benchmarks(candidate_json);
  auto fastest = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  std::vector<SpeedComparison> out;
  for (const auto& entry : base) {
    const std::string name = entry.first;
    const Timings& b = entry.second;
    SpeedComparison s;
    s.name = name;
    s.unit = b.unit;
    s.baseline = fastest(b.times);
    const auto it = cand.find(name);
    // A benchmark the candidate lost, or one that failed or timed nothing, is a regression, as a
    // lost cell is; never "ok".
    if (it == cand.end()) {
      s.regression = true;
      s.note = "missing in " + candidate_json;
    } else if (!it->second.error.empty()) {
      s.regression = true;
      s.note = "errored in " + candidate_json + ": " + it->second.error;
    } else if (!(fastest(it->second.times) > 0) || !std::isfinite(fastest(it->second.times))) {
      s.regression = true;
      s.candidate = fastest(it->second.times);
      s.note = "non-positive time in " + candidate_json;
    } else {
      const Timings& c = it->second;
      s.candidate = fastest(c.times);
      DSP_DEMAND(c.unit == b.unit, "benchmark '" << name << "' is timed in " << b.unit << " in " << baseline_json << " but in "
                                                 << c.unit << " in " << candidate_json);
      if (!b.error.empty() || !(s.baseline > 0) || !std::isfinite(s.baseline)) {
        s.note = "not compared: the baseline's run errored or timed nothing (" + baseline_json + ")";
        s.ratio = 1.0;
      } else {
        s.ratio = s.candidate / s.baseline;
        s.regression = s.ratio > 1.0 + tolerance;
      }
    }
    out.push_back(s);
  }
  return out;
}

Comparison compare_results(const std::string& baseline_dir, const std::string& candidate_dir,
                           const CompareOptions& options) {
  const std::vector<ResultRecord> base_rows = read_results(baseline_dir + "/results.csv", options.names);
  const std::vector<ResultRecord> cand_rows = read_results(candidate_dir + "/results.csv", options.names);
  DSP_DEMAND(!base_rows.empty(), "baseline '" << baseline_dir << "/results.csv' has no result rows");
  demand_one_schedule(baseline_dir, candidate_dir, base_rows, cand_rows);
  const Cells base = group(base_rows);
  const Cells cand = group(cand_rows);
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
    if (!s.note.empty())
      std::snprintf(line, sizeof line, "speed        %-11s %s: %s\n", s.regression ? "regression" : "", s.name.c_str(),
                    s.note.c_str());
    else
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
                          {"ratio", s.ratio}, {"regression", s.regression}, {"note", s.note}});
  if (!c.speed_note.empty()) j["speed_note"] = c.speed_note;
  return j.dump(2) + "\n";
}

}  // namespace dspbench::report
