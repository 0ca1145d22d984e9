// Synthetic results directories for the report tests: rows in the harness's format (a subset
// of its columns), with filter logs beside DSP rows, written under the system temp directory.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"

namespace dspbench::report::testing {

// The tables and categories grids/paper.toml declares (what `dspbench page` renders).
inline const ReportLayout& paper_layout() {
  static const ReportLayout layout = report_layout(load_grid("paper"));
  return layout;
}
inline const TableSpec& paper_table(const std::string& name) {
  for (const auto& t : paper_layout().tables)
    if (t.name == name) return t;
  throw Error("grids/paper.toml declares no table '" + name + "'");
}
// Every table, the paper's five first (the order compare's artefacts_of reads them in).
inline std::vector<TableSpec> paper_tables_first() {
  std::vector<TableSpec> out = paper_layout().paper_tables();
  for (const auto& t : paper_layout().tables)
    if (!t.paper_table) out.push_back(t);
  return out;
}

inline const char* kResultsHeader =
    "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,eval_episodes,config_hash,profile\n";

struct FakeRow {
  std::string task, method, noise = "none", threshold = "none", mode = "none";
  int clean = 100, perturbed = 0;
  uint64_t seed = 1;
  double score = 0;
};

inline std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("dspbench_report_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "cells");
  return dir.string();
}

inline std::string hash_of(const FakeRow& r) {
  return "h" + std::to_string(derive_seed(r.seed, r.task + r.method + r.noise + r.threshold + r.mode +
                                                      std::to_string(r.clean) + "," + std::to_string(r.perturbed)));
}

// A filter log whose recall and accuracy rise along stage 2.
inline void write_fake_filter_log(const std::string& dir, const std::string& hash) {
  std::ostringstream log;
  log << "step,seen,perturbed_seen,dropped,perturbed_dropped,recall,accuracy,precision,kept_fraction,threshold\n";
  for (int step = 10; step <= 60; step += 10)
    log << step << ",320,40,30,20," << 0.3 + step / 100.0 << "," << 0.5 + step / 200.0 << ",0.6,0.9,0.01\n";
  std::filesystem::create_directories(dir + "/cells");
  file_format::write_sealed(dir + "/cells/" + hash + ".filter.csv", "filter_log", log.str());
}

// A grid resembling a sweep: BC/DSP on clean data (10..100), DP/DSP at (25,25) under Gaussian
// and Type 1 noise, offline DSP, six thresholds; `score` gives each run's success rate.
inline void write_fake_results(const std::string& dir, const std::function<double(const FakeRow&)>& score,
                               int seeds = 5,
                               const std::vector<std::string>& tasks = {"NeedleReach", "NeedlePick"}) {
  std::ostringstream out;  // sealed below, as the harness writes it (core/file_format.hpp)
  out << kResultsHeader;
  auto emit = [&](FakeRow r) {
    for (int s = 1; s <= seeds; ++s) {
      r.seed = s;
      r.score = score(r);
      out << r.task << "," << r.method << "," << r.clean << "," << r.perturbed << "," << r.noise << "," << r.threshold << ","
          << r.mode << "," << r.seed << "," << r.score << ",ok,20," << hash_of(r) << ",fake\n";
      if (r.method == "dsp") write_fake_filter_log(dir, hash_of(r));  // a finished DSP run logs its filter
    }
  };
  for (const std::string& task : tasks) {
    for (int n : {10, 25, 50, 75, 100}) {
      emit({task, "bc", "none", "none", "none", n, 0});
      emit({task, "dsp", "none", "mean", "online", n, 0});
    }
    for (const std::string noise : {"gaussian", "type1"}) {
      emit({task, "dp", noise, "none", "none", 25, 25});
      const std::string thr = noise == "gaussian" ? "mean" : "strict";
      emit({task, "dsp", noise, thr, "offline", 25, 25});
      for (const std::string t : {"mean", "strict", "loose", "otsu", "gmm", "kmeans"})
        emit({task, "dsp", noise, t, "online", 25, 25});
    }
  }
  file_format::write_sealed(dir + "/results.csv", "results", out.str());
}

// A plausible score: DSP > Perturbed, more data helps, a little seed noise.
inline double plausible(const FakeRow& r) {
  Rng rng(derive_seed(r.seed, hash_of(r)));
  double base = r.method == "bc" ? 0.2 + 0.005 * r.clean : r.method == "dp" ? 0.3 : 0.5 + 0.004 * std::min(r.clean, 75);
  if (r.method == "dsp" && r.mode == "offline") base -= 0.1;
  return std::clamp(base + rng.uniform(-0.05, 0.05), 0.0, 1.0);
}

// The six PSM and Bi-PSM tasks of the paper's tables 2-5.
inline const std::vector<std::string> kManipulationTasks = {"NeedleReach", "GauzeRetrieve", "NeedlePick",
                                                            "PegTransfer", "NeedleRegrasp", "BiPegTransfer"};

// reported.csv as the suite reads it (paper/, copied into the build's data directory).
inline std::string reported_csv_path() { return paper_numbers_path(); }

// A results directory made of the paper's own noise_types table: for every printed cell, `seeds`
// runs placed symmetrically around the printed value (offsets −1 … +1 times its printed ±, shrunk
// where the range would leave [0, 1]), so every cell's mean is exactly the paper's number.
// Returns the number of cells written.
inline int write_paper_noise_types(const std::string& dir, const std::string& reported_csv, int seeds = 5) {
  std::istringstream in(read_file(reported_csv));
  std::ostringstream out;
  out << kResultsHeader;
  std::string line;
  std::getline(in, line);  // table,row,column,value,ci
  int cells = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f.size() < 4 || f[0] != "noise_types" || f[3] == "--") continue;
    const std::string& column = f[2];  // e.g. Gaussian/DSP
    const auto slash = column.find('/');
    std::string noise = column.substr(0, slash);
    std::transform(noise.begin(), noise.end(), noise.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool dsp = column.substr(slash + 1) == "DSP";
    FakeRow r{f[1], dsp ? "dsp" : "dp", noise, dsp ? (noise.rfind("type", 0) == 0 ? "strict" : "mean") : "none",
              dsp ? "online" : "none", 25, 25};
    const double value = std::stod(f[3]);
    const double ci = f.size() > 4 && !f[4].empty() ? std::stod(f[4]) : 0.0;
    const double spread = std::min({ci, value, 1.0 - value});
    for (int s = 1; s <= seeds; ++s) {
      r.seed = s;
      const double offset = seeds > 1 ? -1.0 + 2.0 * (s - 1) / (seeds - 1) : 0.0;
      r.score = value + offset * spread;
      out << r.task << "," << r.method << "," << r.clean << "," << r.perturbed << "," << r.noise << "," << r.threshold << ","
          << r.mode << "," << r.seed << "," << r.score << ",ok,50," << hash_of(r) << ",paper-table\n";
      if (dsp) write_fake_filter_log(dir, hash_of(r));
    }
    ++cells;
  }
  file_format::write_sealed(dir + "/results.csv", "results", out.str());
  return cells;
}

}  // namespace dspbench::report::testing
