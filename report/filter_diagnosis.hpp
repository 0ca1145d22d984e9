// The filter diagnosis of a results directory's DSP cells (cells/<key>.diagnosis.csv, written by
// the method: dsp/filter_diagnosis.hpp documents the file), read and checked like the filter
// logs, then aggregated per setting over seeds for the page's "Filter diagnosis" section and for
// report/tables/filter_diagnosis.csv (per window) and filter_diagnosis_drops.csv (pooled drops).
//
// Per stage-2 window (the filter log's; the offline pass is step 0), over the seeds: how well δ
// tells D̃'s perturbed samples from the samples the filter may drop (AUROC, average precision),
// what γ reached against the best single cut on δ in hindsight, and δ's distribution per set;
// pooled over stage 2, which clean samples were dropped, by episode step, by what the expert did
// there and by action dimension.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/cell_store.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

// How the row's method_logs lists the diagnosis (dsp::kDiagnosisSuffix and its file kind; the
// report library does not include dsp/, and a test checks the two agree).
inline constexpr const char* kDiagnosisFileSuffix = ".diagnosis.csv";
inline constexpr const char* kDiagnosisFileKind = "filter_diagnosis";

// The file's sets, events and δ statistics, in the order the page shows them.
inline const std::vector<std::string>& diagnosis_sets() {
  static const std::vector<std::string> sets = {"D", "Dtilde_clean", "Dtilde_perturbed"};
  return sets;
}
inline const std::vector<std::string>& diagnosis_events() {
  static const std::vector<std::string> events = {"jaw_change", "waypoint_switch", "neither", "unknown"};
  return events;
}
inline const std::vector<std::string>& diagnosis_delta_stats() {
  static const std::vector<std::string> stats = {"n", "mean", "q05", "q25", "q50", "q75", "q95", "q99"};
  return stats;
}
// The summary keys every window has (a window may leave a value empty: NaN).
const std::vector<std::string>& diagnosis_summary_keys();
// log10 δ histogram: bin 0 is below 10^-5 (and δ = 0), bins 1..24 are [−5 + 0.25 (i−1), −5 + 0.25 i),
// bin 25 is 10^1 and above.
constexpr int kDiagnosisHistBins = 26;
constexpr double kDiagnosisHistLow = -5.0, kDiagnosisHistWidth = 0.25;

// One window of one run's diagnosis.
struct DiagnosisWindow {
  int step = 0;
  std::map<std::string, double> summary;                       // diagnosis_summary_keys()
  std::map<std::string, std::map<std::string, double>> delta;  // set → statistic → value
  std::map<std::string, std::array<double, kDiagnosisHistBins>> hist;  // set → counts
  // The clean samples the filter could drop: scored and dropped ones by step within the episode,
  // by event (diagnosis_events() order), and each dimension's share of their squared error.
  std::vector<double> scored_by_step, dropped_by_step;
  std::array<double, 4> scored_by_event{}, dropped_by_event{};
  std::vector<double> scored_by_dim, dropped_by_dim;
};

// One diagnosis file's windows from its body (the text after any dspbench header line; CSV
// line numbers in messages are offset by `header_lines`); `path` names it in errors.
std::vector<DiagnosisWindow> parse_filter_diagnosis(const std::string& body, const std::string& path, int header_lines = 0);

struct FilterDiagnoses {
  std::map<std::string, std::vector<DiagnosisWindow>> by_hash;  // config_hash → windows
  // config_hash → why a filtered row that had something to filter has no diagnosis.
  std::map<std::string, std::string> missing;
};
// Why a row has none: it was written before dspbench had one (no method_logs, or empty), or it failed.
inline constexpr const char* kNoDiagnosisBefore = "no diagnosis (cells written before dspbench had one)";
inline constexpr const char* kNoDiagnosisFailed = "no diagnosis (the run failed before its filter closed a window)";

// config_hash → the row's method_logs ("<suffix>=<kind> ...") from a results CSV; empty when the
// file has no method_logs column (rows written before it existed).
std::map<std::string, std::string> read_method_logs(const std::string& results_csv);
// The diagnosis of every filtered row that lists one in `method_logs`. A listed file that is
// missing, damaged or malformed is an Error naming it and saying to rerun the sweep.
FilterDiagnoses read_filter_diagnoses(const CellStore& cells, const std::vector<ResultRecord>& results,
                                      const std::map<std::string, std::string>& method_logs);

// ---- Aggregation per setting over seeds

// Over the runs that have a value (NaN ones are left out): their mean, min and max.
struct Spread {
  double mean = NAN, min = NAN, max = NAN;
  int n = 0;
};
Spread spread_of(const std::vector<double>& values);

// One window step of a group: what each of its runs' windows at that step says.
struct DiagnosisWindowSummary {
  int step = 0;
  int runs = 0;
  std::map<std::string, Spread> summary;  // diagnosis_summary_keys() and "perturbed_share" (n_perturbed / n_droppable)
  std::map<std::string, std::map<std::string, Spread>> delta;  // set → statistic
};

// A pooled row of clean drops: by step (key: the step), event (its name) or dimension (its index).
struct CleanDropRow {
  std::string key, label;  // label: "jaw" for a jaw dimension, else empty
  // Counts (by step, by event); NaN by dimension.
  double scored = NAN, dropped = NAN, drop_rate = NAN;
  // This key's share of the scored and of the dropped (samples; by dimension, of the squared
  // error) and dropped_share / scored_share (by event: the enrichment).
  double scored_share = NAN, dropped_share = NAN, ratio = NAN;
};

struct DiagnosisGroup {
  std::string task, method, noise, threshold, mode;
  int clean = 0, perturbed = 0;
  bool filter_clean = false;
  int runs = 0;                      // runs with a diagnosis
  std::map<std::string, int> missing;  // why the others have none → how many
  std::vector<DiagnosisWindowSummary> windows;  // by step
  // Each run's last window: δ per set and statistic over the runs, the log10 δ counts pooled
  // over them, and their mean γ.
  std::map<std::string, std::map<std::string, Spread>> last_delta;
  std::map<std::string, std::array<double, kDiagnosisHistBins>> last_hist;
  Spread last_gamma;
  // Pooled over every window of every run: the clean droppable samples.
  double clean_scored = 0, clean_dropped = 0;
  std::vector<CleanDropRow> by_step, by_event, by_dim;
  bool jaw_dims_known = false;  // the task is in the jaw table (ReportLayout::jaw_dims)
  std::string label() const;  // "NeedlePick (25,25) gaussian, dsp mean online"
};

// Groups every filtered row that has something to filter (perturbed > 0 or filter_clean) by
// task, method, mix, noise, threshold, mode and reading, in the rows' order. `jaw_dims`: task →
// the action dimensions that command a jaw (ReportLayout::jaw_dims).
std::vector<DiagnosisGroup> aggregate_diagnoses(const std::vector<ResultRecord>& results, const FilterDiagnoses& diagnoses,
                                                const std::map<std::string, std::vector<int>>& jaw_dims);

// The CSV tables: one row per group and window (every summary value's mean, min and max over
// the seeds, δ statistics' means per set), and one per group and pooled clean-drop row.
std::string diagnosis_windows_csv(const std::vector<DiagnosisGroup>& groups);
std::string diagnosis_drops_csv(const std::vector<DiagnosisGroup>& groups);

// Indices of the windows the page's table shows: all up to 6, else the first, the last and
// four evenly spaced between.
std::vector<size_t> shown_windows(size_t n);

// ---- The page's section

struct DiagnosisSection {
  std::string html;  // the <h2 id="diagnosis"> section
  int figures = 0;   // drawn
};
// The HTML, and (when `gnuplot` is not empty) the section's figures drawn into `fig_dir` as
// diagnosis_<group index>_delta and diagnosis_<group index>_drops; files written are appended
// to `files`, gnuplot failures to `notes`. `fig_href`: the figures' directory as the page links it.
DiagnosisSection diagnosis_section(const std::vector<DiagnosisGroup>& groups, const std::string& gnuplot,
                                   const std::string& fig_dir, const std::string& fig_href, std::vector<std::string>& files,
                                   std::vector<std::string>& notes);

}  // namespace dspbench::report
