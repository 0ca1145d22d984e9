// Reading the DSP cells' filter diagnoses (cells/<key>.diagnosis.csv) and aggregating them per
// setting over seeds (report/filter_diagnosis.hpp).
#include "report/filter_diagnosis.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/text.hpp"

namespace dspbench::report {

const std::vector<std::string>& diagnosis_summary_keys() {
  static const std::vector<std::string> keys = {
      "n_droppable",        "n_perturbed",           "auroc",
      "average_precision",  "gamma_mean",            "gamma_recall",
      "gamma_precision",    "gamma_accuracy",        "best_f1_threshold",
      "best_f1_recall",     "best_f1_precision",     "best_f1_accuracy",
      "best_accuracy_threshold", "best_accuracy_recall", "best_accuracy_precision",
      "best_accuracy_accuracy"};
  return keys;
}

namespace {

constexpr const char* kRerun = "; rerun dspbench sweep to recompute the cell";

[[noreturn]] void malformed(const std::string& path, int line, const std::string& what) {
  DSP_FAIL("cannot read filter diagnosis '" << path << "': line " << line << ": " << what << kRerun);
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// A whole field as a number: "" is NaN (the writer's empty value); anything else must parse to its end.
bool parse_number(const std::string& s, double& out) {
  if (s.empty()) {
    out = NAN;
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}
bool parse_count(const std::string& s, double& out) {
  return !s.empty() && parse_number(s, out) && std::isfinite(out) && out >= 0 && out == std::floor(out);
}
bool parse_index(const std::string& s, int& out) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  out = std::stoi(s);
  return true;
}

// What a window must hold once all its rows are read (`seen`: "section,key" of each row).
void check_window(const DiagnosisWindow& w, const std::set<std::string>& seen, const std::vector<DiagnosisWindow>& done,
                  const std::string& path) {
  std::string lacking;
  auto need = [&](const std::string& row) {
    if (lacking.empty() && !seen.count(row)) lacking = row;
  };
  for (const auto& k : diagnosis_summary_keys()) need("summary," + k);
  for (const auto& set : diagnosis_sets()) {
    for (const auto& s : diagnosis_delta_stats()) need("delta." + set + "," + s);
    need("hist." + set + ",-inf");
    for (int b = 1; b < kDiagnosisHistBins; ++b)
      need("hist." + set + "," + text::shortest(kDiagnosisHistLow + (b - 1) * kDiagnosisHistWidth));
  }
  for (const char* which : {"clean_scored", "clean_dropped"}) {
    for (const auto& e : diagnosis_events()) need(std::string(which) + ".by_event," + e);
    need(std::string(which) + ".by_step,0");
    need(std::string(which) + ".by_dim,0");
  }
  DSP_DEMAND(lacking.empty(), "cannot read filter diagnosis '" << path << "': the window at step " << w.step
                                                               << " has no row '" << lacking << "'" << kRerun);
  DSP_DEMAND(w.scored_by_step.size() == w.dropped_by_step.size() && w.scored_by_dim.size() == w.dropped_by_dim.size(),
             "cannot read filter diagnosis '" << path << "': the window at step " << w.step
                                              << " has scored and dropped rows of different lengths" << kRerun);
  DSP_DEMAND(done.empty() || (done.front().scored_by_step.size() == w.scored_by_step.size() &&
                              done.front().scored_by_dim.size() == w.scored_by_dim.size()),
             "cannot read filter diagnosis '" << path << "': the window at step " << w.step
                                              << " has another episode length or action dimension than the first window"
                                              << kRerun);
  double by_step = 0, by_event = 0;
  for (size_t t = 0; t < w.scored_by_step.size(); ++t) {
    DSP_DEMAND(w.dropped_by_step[t] <= w.scored_by_step[t], "cannot read filter diagnosis '"
                                                                << path << "': the window at step " << w.step << " dropped "
                                                                << w.dropped_by_step[t] << " clean samples at episode step "
                                                                << t << " of " << w.scored_by_step[t] << " scored" << kRerun);
    by_step += w.scored_by_step[t];
  }
  for (size_t e = 0; e < 4; ++e) {
    DSP_DEMAND(w.dropped_by_event[e] <= w.scored_by_event[e],
               "cannot read filter diagnosis '" << path << "': the window at step " << w.step << " dropped more "
                                                << diagnosis_events()[e] << " samples than it scored" << kRerun);
    by_event += w.scored_by_event[e];
  }
  DSP_DEMAND(by_step == by_event, "cannot read filter diagnosis '" << path << "': the window at step " << w.step << " scored "
                                                                   << by_step << " clean samples by step but " << by_event
                                                                   << " by event" << kRerun);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  return "\"" + text::replace_all(s, "\"", "\"\"") + "\"";
}
std::string num(double x) {
  if (std::isnan(x)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

}  // namespace

std::vector<DiagnosisWindow> parse_filter_diagnosis(const std::string& body, const std::string& path, int header_lines) {
  std::vector<DiagnosisWindow> windows;
  std::istringstream in(body);
  std::string line;
  int number = header_lines + 1;
  if (!std::getline(in, line) || line != "step,section,key,value")
    malformed(path, number, "expected the header 'step,section,key,value'");
  DiagnosisWindow w;
  std::set<std::string> seen;
  bool open = false;
  while (std::getline(in, line)) {
    ++number;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != 4) malformed(path, number, "expected 4 fields (step,section,key,value), got '" + line + "'");
    int step = 0;
    if (!parse_index(f[0], step)) malformed(path, number, "step '" + f[0] + "' is not a non-negative integer");
    if (!open || step != w.step) {
      if (open) {
        check_window(w, seen, windows, path);
        if (step < w.step)
          malformed(path, number, "step " + f[0] + " after step " + std::to_string(w.step) + ": windows must be in step order");
        windows.push_back(std::move(w));
      }
      w = DiagnosisWindow{};
      w.step = step;
      seen.clear();
      open = true;
    }
    const std::string& section = f[1];
    const std::string& key = f[2];
    if (!seen.insert(section + "," + key).second)
      malformed(path, number, "a second row '" + section + "," + key + "' in the window at step " + f[0]);
    double value = 0;
    const std::string dot_set = section.substr(section.find('.') == std::string::npos ? section.size() : section.find('.') + 1);
    if (section == "summary") {
      if (index_of(diagnosis_summary_keys(), key) < 0) malformed(path, number, "unknown summary key '" + key + "'");
      if (!parse_number(f[3], value)) malformed(path, number, "value '" + f[3] + "' is not a number");
      w.summary[key] = value;
    } else if (section.rfind("delta.", 0) == 0 && index_of(diagnosis_sets(), dot_set) >= 0) {
      if (index_of(diagnosis_delta_stats(), key) < 0) malformed(path, number, "unknown statistic '" + key + "'");
      if (!parse_number(f[3], value)) malformed(path, number, "value '" + f[3] + "' is not a number");
      w.delta[dot_set][key] = value;
    } else if (section.rfind("hist.", 0) == 0 && index_of(diagnosis_sets(), dot_set) >= 0) {
      int bin = -1;
      double edge = 0;
      if (key == "-inf") {
        bin = 0;
      } else if (parse_number(key, edge) && std::isfinite(edge)) {
        const double i = (edge - kDiagnosisHistLow) / kDiagnosisHistWidth;
        if (std::fabs(i - std::round(i)) < 1e-9 && std::round(i) >= 0 && std::round(i) <= kDiagnosisHistBins - 2)
          bin = 1 + static_cast<int>(std::round(i));
      }
      if (bin < 0) malformed(path, number, "'" + key + "' is not a bin edge of the log10 δ histogram");
      if (!parse_count(f[3], value)) malformed(path, number, "count '" + f[3] + "' is not a non-negative integer");
      w.hist[dot_set][static_cast<size_t>(bin)] = value;
    } else if (section == "clean_scored.by_step" || section == "clean_dropped.by_step") {
      std::vector<double>& v = section == "clean_scored.by_step" ? w.scored_by_step : w.dropped_by_step;
      int t = -1;
      if (!parse_index(key, t) || static_cast<size_t>(t) != v.size())
        malformed(path, number, "episode step '" + key + "' is not the next one (" + std::to_string(v.size()) + ")");
      if (!parse_count(f[3], value)) malformed(path, number, "count '" + f[3] + "' is not a non-negative integer");
      v.push_back(value);
    } else if (section == "clean_scored.by_event" || section == "clean_dropped.by_event") {
      const int e = index_of(diagnosis_events(), key);
      if (e < 0) malformed(path, number, "unknown event '" + key + "'");
      if (!parse_count(f[3], value)) malformed(path, number, "count '" + f[3] + "' is not a non-negative integer");
      (section == "clean_scored.by_event" ? w.scored_by_event : w.dropped_by_event)[static_cast<size_t>(e)] = value;
    } else if (section == "clean_scored.by_dim" || section == "clean_dropped.by_dim") {
      std::vector<double>& v = section == "clean_scored.by_dim" ? w.scored_by_dim : w.dropped_by_dim;
      int j = -1;
      if (!parse_index(key, j) || static_cast<size_t>(j) != v.size())
        malformed(path, number, "action dimension '" + key + "' is not the next one (" + std::to_string(v.size()) + ")");
      if (!parse_number(f[3], value) || (!std::isnan(value) && !(value >= 0 && value <= 1 + 1e-6)))
        malformed(path, number, "share '" + f[3] + "' is not a number in [0, 1]");
      v.push_back(value);
    } else {
      malformed(path, number, "unknown section '" + section + "'");
    }
  }
  DSP_DEMAND(open, "cannot read filter diagnosis '" << path << "': it has no window" << kRerun);
  check_window(w, seen, windows, path);
  windows.push_back(std::move(w));
  return windows;
}

std::map<std::string, std::string> read_method_logs(const std::string& path) {
  std::map<std::string, std::string> out;
  const file_format::Contents file = file_format::read_checked(path, "results");
  try {
    io::CSVReader<2, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), file.body.data(),
                                                                              file.body.data() + file.body.size());
    in.read_header(io::ignore_extra_column | io::ignore_missing_column, "config_hash", "method_logs");
    if (!in.has_column("config_hash") || !in.has_column("method_logs")) return out;
    std::string hash, logs;
    while (in.read_row(hash, logs)) out[hash] = logs;
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read results '" << path << "': " << e.what());
  }
  return out;
}

FilterDiagnoses read_filter_diagnoses(const CellStore& cells, const std::vector<ResultRecord>& results,
                                      const std::map<std::string, std::string>& method_logs) {
  FilterDiagnoses out;
  for (const auto& r : results) {
    if (!r.filtered() || r.config_hash.empty()) continue;
    const auto logs = method_logs.find(r.config_hash);
    std::string listed;  // the suffix the row lists its diagnosis under, if it does
    if (logs != method_logs.end()) {
      std::istringstream entries(logs->second);
      for (std::string entry; entries >> entry;) {
        const size_t eq = entry.find('=');
        if (eq != std::string::npos && entry.substr(eq + 1) == kDiagnosisFileKind) listed = entry.substr(0, eq);
      }
    }
    if (listed.empty()) {
      // Nothing to filter (clean data, D not droppable): no diagnosis is due.
      if (r.perturbed > 0 || r.filter_clean) out.missing[r.config_hash] = r.status == "ok" ? kNoDiagnosisBefore : kNoDiagnosisFailed;
      continue;
    }
    DSP_DEMAND(listed == kDiagnosisFileSuffix, "result " << r.config_hash << " lists its filter diagnosis as '" << listed
                                                         << "', expected '" << kDiagnosisFileSuffix << "'");
    const std::string path = cells.log_path(r.config_hash, kDiagnosisFileSuffix);
    DSP_DEMAND(file_exists(path), "filter diagnosis '" << path << "' of result " << r.config_hash << " is missing" << kRerun);
    file_format::Contents file;
    try {
      file = file_format::read_checked(path, kDiagnosisFileKind);
    } catch (const Error& e) {
      DSP_FAIL("cannot read the filter diagnosis of result " << r.config_hash << ": " << e.what() << kRerun);
    }
    out.by_hash[r.config_hash] = parse_filter_diagnosis(file.body, path, file.header_lines);
  }
  return out;
}

// ---- aggregation

Spread spread_of(const std::vector<double>& values) {
  Spread s;
  double sum = 0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    if (s.n == 0 || v < s.min) s.min = v;
    if (s.n == 0 || v > s.max) s.max = v;
    sum += v;
    ++s.n;
  }
  if (s.n) s.mean = sum / s.n;
  return s;
}

std::string DiagnosisGroup::label() const {
  return task + " (" + std::to_string(clean) + "," + std::to_string(perturbed) + ") " + noise + ", " + method + " " + threshold +
         " " + mode + (filter_clean ? ", D filtered too" : "");
}

namespace {

double ratio_or_nan(double a, double b) { return b > 0 ? a / b : NAN; }

void pool_drops(DiagnosisGroup& g, const std::vector<const std::vector<DiagnosisWindow>*>& runs,
                const std::vector<int>* jaw) {
  size_t steps = 0, dims = 0;
  for (const auto* windows : runs)
    for (const auto& w : *windows) {
      steps = std::max(steps, w.scored_by_step.size());
      dims = std::max(dims, w.scored_by_dim.size());
    }
  std::vector<double> scored_step(steps, 0), dropped_step(steps, 0);
  std::array<double, 4> scored_event{}, dropped_event{};
  // By dimension each window gives shares: pooled, each window's share weighs by its number of
  // samples (the file keeps no squared-error totals).
  std::vector<double> scored_dim(dims, 0), dropped_dim(dims, 0);
  double scored_weight = 0, dropped_weight = 0;
  for (const auto* windows : runs)
    for (const auto& w : *windows) {
      double n_scored = 0, n_dropped = 0;
      for (size_t t = 0; t < w.scored_by_step.size(); ++t) {
        scored_step[t] += w.scored_by_step[t];
        dropped_step[t] += w.dropped_by_step[t];
      }
      for (size_t e = 0; e < 4; ++e) {
        scored_event[e] += w.scored_by_event[e];
        dropped_event[e] += w.dropped_by_event[e];
        n_scored += w.scored_by_event[e];
        n_dropped += w.dropped_by_event[e];
      }
      const bool scored_known = std::none_of(w.scored_by_dim.begin(), w.scored_by_dim.end(), [](double x) { return std::isnan(x); });
      const bool dropped_known =
          std::none_of(w.dropped_by_dim.begin(), w.dropped_by_dim.end(), [](double x) { return std::isnan(x); });
      if (scored_known && n_scored > 0) {
        for (size_t j = 0; j < w.scored_by_dim.size(); ++j) scored_dim[j] += n_scored * w.scored_by_dim[j];
        scored_weight += n_scored;
      }
      if (dropped_known && n_dropped > 0) {
        for (size_t j = 0; j < w.dropped_by_dim.size(); ++j) dropped_dim[j] += n_dropped * w.dropped_by_dim[j];
        dropped_weight += n_dropped;
      }
    }
  for (size_t e = 0; e < 4; ++e) g.clean_scored += scored_event[e], g.clean_dropped += dropped_event[e];
  for (size_t t = 0; t < steps; ++t) {
    CleanDropRow row;
    row.key = std::to_string(t);
    row.scored = scored_step[t];
    row.dropped = dropped_step[t];
    row.drop_rate = ratio_or_nan(row.dropped, row.scored);
    row.scored_share = ratio_or_nan(row.scored, g.clean_scored);
    row.dropped_share = ratio_or_nan(row.dropped, g.clean_dropped);
    row.ratio = ratio_or_nan(row.dropped_share, row.scored_share);
    g.by_step.push_back(row);
  }
  for (size_t e = 0; e < 4; ++e) {
    CleanDropRow row;
    row.key = diagnosis_events()[e];
    row.scored = scored_event[e];
    row.dropped = dropped_event[e];
    row.drop_rate = ratio_or_nan(row.dropped, row.scored);
    row.scored_share = ratio_or_nan(row.scored, g.clean_scored);
    row.dropped_share = ratio_or_nan(row.dropped, g.clean_dropped);
    row.ratio = ratio_or_nan(row.dropped_share, row.scored_share);
    g.by_event.push_back(row);
  }
  for (size_t j = 0; j < dims; ++j) {
    CleanDropRow row;
    row.key = std::to_string(j);
    if (jaw && std::find(jaw->begin(), jaw->end(), static_cast<int>(j)) != jaw->end()) row.label = "jaw";
    row.scored_share = ratio_or_nan(scored_dim[j], scored_weight);
    row.dropped_share = ratio_or_nan(dropped_dim[j], dropped_weight);
    row.ratio = ratio_or_nan(row.dropped_share, row.scored_share);
    g.by_dim.push_back(row);
  }
}

}  // namespace

std::vector<DiagnosisGroup> aggregate_diagnoses(const std::vector<ResultRecord>& results, const FilterDiagnoses& diagnoses,
                                                const std::map<std::string, std::vector<int>>& jaw_dims) {
  using Key = std::tuple<std::string, std::string, int, int, std::string, std::string, std::string, bool>;
  std::map<Key, DiagnosisGroup> groups;
  std::map<Key, std::vector<const ResultRecord*>> rows;
  for (const auto& r : results) {
    if (!r.filtered() || r.config_hash.empty() || (r.perturbed == 0 && !r.filter_clean)) continue;
    const bool has = diagnoses.by_hash.count(r.config_hash) > 0;
    const auto missing = diagnoses.missing.find(r.config_hash);
    if (!has && missing == diagnoses.missing.end()) continue;
    const Key key{r.task, r.method, r.clean, r.perturbed, r.noise, r.threshold, r.mode, r.filter_clean};
    DiagnosisGroup& g = groups[key];
    if (g.task.empty()) {
      g.task = r.task, g.method = r.method, g.noise = r.noise, g.threshold = r.threshold, g.mode = r.mode;
      g.clean = r.clean, g.perturbed = r.perturbed, g.filter_clean = r.filter_clean;
    }
    if (has) rows[key].push_back(&r);
    else ++g.missing[missing->second];
  }
  std::vector<DiagnosisGroup> out;
  for (auto& entry : groups) {
    DiagnosisGroup& g = entry.second;
    // In seed order, not the file's (key order): sums must not depend on the commit in the key.
    std::vector<const ResultRecord*> members = rows[entry.first];
    std::stable_sort(members.begin(), members.end(), [](const ResultRecord* a, const ResultRecord* b) { return a->seed < b->seed; });
    std::vector<const std::vector<DiagnosisWindow>*> runs;
    for (const ResultRecord* r : members) runs.push_back(&diagnoses.by_hash.at(r->config_hash));
    g.runs = static_cast<int>(runs.size());
    std::map<int, std::vector<const DiagnosisWindow*>> by_step;
    for (const auto* windows : runs)
      for (const auto& w : *windows) by_step[w.step].push_back(&w);
    for (const auto& step_windows : by_step) {
      DiagnosisWindowSummary s;
      s.step = step_windows.first;
      s.runs = static_cast<int>(step_windows.second.size());
      for (const auto& k : diagnosis_summary_keys()) {
        std::vector<double> v;
        for (const DiagnosisWindow* w : step_windows.second) v.push_back(w->summary.at(k));
        s.summary[k] = spread_of(v);
      }
      std::vector<double> share;
      for (const DiagnosisWindow* w : step_windows.second)
        share.push_back(ratio_or_nan(w->summary.at("n_perturbed"), w->summary.at("n_droppable")));
      s.summary["perturbed_share"] = spread_of(share);
      for (const auto& set : diagnosis_sets())
        for (const auto& stat : diagnosis_delta_stats()) {
          std::vector<double> v;
          for (const DiagnosisWindow* w : step_windows.second) v.push_back(w->delta.at(set).at(stat));
          s.delta[set][stat] = spread_of(v);
        }
      g.windows.push_back(std::move(s));
    }
    std::vector<double> gammas;
    for (const auto& set : diagnosis_sets()) {
      g.last_hist[set].fill(0);
      for (const auto& stat : diagnosis_delta_stats()) {
        std::vector<double> v;
        for (const auto* windows : runs) v.push_back(windows->back().delta.at(set).at(stat));
        g.last_delta[set][stat] = spread_of(v);
      }
      for (const auto* windows : runs)
        for (int b = 0; b < kDiagnosisHistBins; ++b) g.last_hist[set][b] += windows->back().hist.at(set)[b];
    }
    for (const auto* windows : runs) gammas.push_back(windows->back().summary.at("gamma_mean"));
    g.last_gamma = spread_of(gammas);
    const auto jaw = jaw_dims.find(g.task);
    g.jaw_dims_known = jaw != jaw_dims.end();
    if (!runs.empty()) pool_drops(g, runs, g.jaw_dims_known ? &jaw->second : nullptr);
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<size_t> shown_windows(size_t n) {
  std::vector<size_t> out;
  if (n <= 6) {
    for (size_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  for (size_t i = 0; i < 6; ++i) {
    const size_t k = static_cast<size_t>(std::llround(static_cast<double>(i) * static_cast<double>(n - 1) / 5.0));
    if (out.empty() || out.back() != k) out.push_back(k);
  }
  return out;
}

namespace {
const std::vector<std::string>& window_metrics() {
  static const std::vector<std::string> metrics = [] {
    std::vector<std::string> m = {"n_droppable", "n_perturbed", "perturbed_share"};
    for (const auto& k : diagnosis_summary_keys())
      if (k != "n_droppable" && k != "n_perturbed") m.push_back(k);
    return m;
  }();
  return metrics;
}
std::string group_columns(const DiagnosisGroup& g) {
  return csv_field(g.task) + "," + csv_field(g.method) + "," + std::to_string(g.clean) + "," + std::to_string(g.perturbed) + "," +
         csv_field(g.noise) + "," + csv_field(g.threshold) + "," + csv_field(g.mode) + "," + (g.filter_clean ? "true" : "false") +
         "," + std::to_string(g.runs);
}
constexpr const char* kGroupHeader = "task,method,clean,perturbed,noise,threshold,mode,filter_clean,runs";
}  // namespace

std::string diagnosis_windows_csv(const std::vector<DiagnosisGroup>& groups) {
  std::ostringstream out;
  out << kGroupHeader << ",step,window_runs";
  for (const auto& m : window_metrics()) out << "," << m << "_mean," << m << "_min," << m << "_max";
  for (const auto& set : diagnosis_sets())
    for (const auto& stat : diagnosis_delta_stats()) out << ",delta_" << set << "_" << stat;
  out << "\n";
  for (const auto& g : groups)
    for (const auto& w : g.windows) {
      out << group_columns(g) << "," << w.step << "," << w.runs;
      for (const auto& m : window_metrics()) {
        const Spread& s = w.summary.at(m);
        out << "," << num(s.mean) << "," << num(s.min) << "," << num(s.max);
      }
      for (const auto& set : diagnosis_sets())
        for (const auto& stat : diagnosis_delta_stats()) out << "," << num(w.delta.at(set).at(stat).mean);
      out << "\n";
    }
  return out.str();
}

std::string diagnosis_drops_csv(const std::vector<DiagnosisGroup>& groups) {
  std::ostringstream out;
  out << kGroupHeader << ",by,key,label,scored,dropped,drop_rate,scored_share,dropped_share,ratio\n";
  for (const auto& g : groups)
    for (const auto& [by, rows] : {std::pair<const char*, const std::vector<CleanDropRow>*>{"step", &g.by_step},
                                   {"event", &g.by_event},
                                   {"dim", &g.by_dim}})
      for (const auto& row : *rows)
        out << group_columns(g) << "," << by << "," << row.key << "," << row.label << "," << num(row.scored) << ","
            << num(row.dropped) << "," << num(row.drop_rate) << "," << num(row.scored_share) << "," << num(row.dropped_share)
            << "," << num(row.ratio) << "\n";
  return out.str();
}

}  // namespace dspbench::report
