// The nightly gate's error rates, simulated on the quick grid's shape: the paper grid's cells (every
// table cell the suite runs, plus the thresholds figure's other thresholds), each belonging to the
// artefacts `compare` assigns it to. A cell's true success rate is drawn once per grid; a run's
// score is Binomial(20 episodes, rate + N(0, 0.1) seed-to-seed training noise) / 20.
//   - null pairs: baseline and candidate drawn from the same distribution; the run-level false-
//     alarm rate is the fraction of pairs the gate fails;
//   - power: the candidate's rate drops by 0.10 in every cell of one artefact; the fraction of
//     pairs the gate fails naming that artefact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/rng.hpp"
#include "report/compare.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

struct SimCell {
  std::vector<std::string> artefacts;
  double rate = 0;  // the cell's true success rate
};

// The runnable cells of the paper grid (NeedleReach has no Type 3), deduplicated as the sweep does.
std::vector<ResultRecord> quick_grid_cells() {
  const std::vector<TableSpec> tables = testing::paper_tables_first();
  std::set<std::tuple<std::string, std::string, std::string, std::string, std::string, int, int>> seen;
  std::vector<ResultRecord> out;
  auto add = [&](const ResultRecord& r) {
    if (r.task == "NeedleReach" && r.noise == "type3") return;
    if (seen.insert({r.task, r.method, r.noise, r.threshold, r.mode, r.clean, r.perturbed}).second) out.push_back(r);
  };
  for (const auto& t : tables)
    for (const auto& c : t.cells)
      for (const auto& task : c.tasks.empty() ? std::vector<std::string>{c.task} : c.tasks) {
        ResultRecord r;
        r.task = task;
        r.method = c.method;
        r.noise = c.noise_of(task);  // PegTransfer's trajectory column is Type 2
        r.clean = c.clean;
        r.perturbed = c.perturbed;
        r.threshold = c.method == "dsp" ? c.threshold : "none";
        r.mode = c.method == "dsp" ? c.mode : "none";
        add(r);
      }
  // The grid's baselines artefact also runs ActiveTrack and DP on clean data, which the paper's
  // table does not print.
  for (const std::string task : {"ECMReach", "MisOrient", "StaticTrack", "ActiveTrack", "NeedleReach", "GauzeRetrieve",
                                 "NeedlePick", "PegTransfer", "NeedleRegrasp", "BiPegTransfer"})
    for (const std::string method : {"bc", "dp", "dsp"}) {
      ResultRecord r;
      r.task = task;
      r.method = method;
      r.noise = "none";
      r.clean = 100;
      r.threshold = method == "dsp" ? "mean" : "none";
      r.mode = method == "dsp" ? "online" : "none";
      add(r);
    }
  for (const std::string task : {"NeedlePick", "BiPegTransfer"})  // the thresholds figure
    for (const std::string noise : {"gaussian", "type1"})
      for (const std::string thr : {"mean", "strict", "strict_var", "loose", "otsu", "gmm", "kmeans"}) {
        ResultRecord r;
        r.task = task;
        r.method = "dsp";
        r.noise = noise;
        r.threshold = thr;
        r.mode = "online";
        r.clean = r.perturbed = 25;
        add(r);
      }
  for (const std::string task : {"NeedleReach", "GauzeRetrieve", "NeedlePick", "PegTransfer", "NeedleRegrasp",
                                 "BiPegTransfer"})  // strict_readings: strict's second reading (strict is in noise_types)
    for (const std::string noise : {"type1", "type2", "type3"}) {
      ResultRecord r;
      r.task = task;
      r.method = "dsp";
      r.noise = noise;
      r.threshold = "strict_var";
      r.mode = "online";
      r.clean = r.perturbed = 25;
      add(r);
    }
  return out;
}

double run_score(double rate, Rng& rng) {
  const double q = std::clamp(rate + rng.normal(0.0, 0.1), 0.0, 1.0);
  int wins = 0;
  for (int e = 0; e < 20; ++e) wins += rng.bernoulli(q);
  return wins / 20.0;
}

struct Rates {
  double false_alarm = 0;
  std::map<std::string, double> power;  // artefact → fraction of pairs failing and naming it
};

// Monte Carlo error of a rate estimated from n pairs, at the rate 0.05 the gate is held to.
double standard_error(int n) { return std::sqrt(0.05 * 0.95 / n); }

Rates simulate(int seeds, int null_pairs, int power_pairs, uint64_t seed) {
  std::vector<SimCell> cells;
  std::set<std::string> artefacts;
  for (const auto& r : quick_grid_cells()) {
    cells.push_back({artefacts_of(r, testing::paper_layout().tables), 0});
    artefacts.insert(cells.back().artefacts.begin(), cells.back().artefacts.end());
  }
  Rng rng(seed);
  CompareOptions o;
  o.tables = testing::paper_layout().tables;
  o.permutations = 250;  // any count gives an exact level; fewer only coarsen the p-values
  auto pair = [&](const std::string& dropped, uint64_t index) {
    for (auto& c : cells) c.rate = rng.uniform(0.05, 0.95);
    std::vector<CellRuns> runs;
    for (const auto& c : cells) {
      CellRuns r;
      r.artefacts = c.artefacts;
      const bool hit = std::find(c.artefacts.begin(), c.artefacts.end(), dropped) != c.artefacts.end();
      for (int s = 0; s < seeds; ++s) {
        r.baseline.push_back(run_score(c.rate, rng));
        r.candidate.push_back(run_score(hit ? std::max(0.0, c.rate - 0.10) : c.rate, rng));
      }
      runs.push_back(std::move(r));
    }
    o.seed = index;
    return artefact_gate(runs, o);
  };
  Rates out;
  int alarms = 0;
  for (int i = 0; i < null_pairs; ++i) {
    bool any = false;
    for (const auto& v : pair("", i)) any = any || v.regression;
    alarms += any;
  }
  out.false_alarm = static_cast<double>(alarms) / null_pairs;
  for (const auto& a : artefacts) {
    int caught = 0;
    for (int i = 0; i < power_pairs; ++i)
      for (const auto& v : pair(a, 1000000 + i))
        caught += v.artefact == a && v.regression;
    out.power[a] = static_cast<double>(caught) / power_pairs;
  }
  std::printf("gate, %d seeds, %zu cells: false-alarm rate %.3f (Monte Carlo s.e. %.3f) over %d null pairs; power for a "
              "0.10 drop (%d pairs each):",
              seeds, cells.size(), out.false_alarm, standard_error(null_pairs), null_pairs, power_pairs);
  for (const auto& [a, p] : out.power) {
    int n = 0;
    for (const auto& c : cells) n += std::count(c.artefacts.begin(), c.artefacts.end(), a) > 0;
    std::printf(" %s (%d cells) %.2f;", a.c_str(), n, p);
  }
  std::printf("\n");
  return out;
}

TEST(GateSimulation, QuickGridShapeHasTheCellsOfThePaperGrid) {
  const auto cells = quick_grid_cells();
  EXPECT_EQ(cells.size(), 248u);  // `dspbench sweep --dry-run --profile quick`: 744 runs of 3 seeds
  std::map<std::string, int> per;
  for (const auto& r : cells)
    for (const auto& a : artefacts_of(r, testing::paper_layout().tables)) ++per[a];
  EXPECT_EQ(per["noise_types"], 70);
  EXPECT_EQ(per["demo_counts"], 60);
  EXPECT_EQ(per["baselines"], 20);  // BC and DSP on the nine tasks the paper reports, and on ActiveTrack
  EXPECT_EQ(per["needle_reach"], 6);
  // the thresholds figure's non-default thresholds, strict_readings' μ̂ − σ̂² cells and DP on clean
  // data (but NeedleReach's, in needle_reach), which no table prints; the thresholds figure's two
  // type-1 strict_var cells are strict_readings' too
  EXPECT_EQ(per["other"], 24 + 17 - 2 + 9);
}

// Holm over permutation p-values bounds the rate by 0.05 in theory, and with nearly independent
// artefacts it sits just below it; the estimate is held to 0.05 up to three Monte Carlo standard
// errors (a per-cell rule fails nearly every pair, one unadjusted test per artefact about 30 %).
constexpr int kNullPairs = 500;

TEST(GateSimulation, FalseAlarmRateAndPowerAtThreeSeeds) {
  const Rates r = simulate(3, kNullPairs, 60, 3);
  EXPECT_LE(r.false_alarm, 0.05 + 3 * standard_error(kNullPairs));
  // Artefacts of many cells catch a 0.10 drop nearly always; baselines (18 cells) mostly,
  // needle_reach (6 cells) seldom (printed, not asserted).
  for (const std::string a : {"noise_types", "mixes", "filter_modes", "demo_counts", "other"})
    EXPECT_GE(r.power.at(a), 0.9) << a;
  EXPECT_GE(r.power.at("baselines"), 0.6);
}

TEST(GateSimulation, FalseAlarmRateAndPowerAtFiveSeeds) {
  const Rates r = simulate(5, kNullPairs, 60, 5);
  EXPECT_LE(r.false_alarm, 0.05 + 3 * standard_error(kNullPairs));
  for (const std::string a : {"noise_types", "mixes", "filter_modes", "demo_counts", "baselines", "other"})
    EXPECT_GE(r.power.at(a), 0.9) << a;
}

TEST(GateSimulation, AdjustmentsMatchTheirDefinitions) {
  // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") and "BH"
  const std::vector<double> p = {0.01, 0.04, 0.03, 0.005};
  const auto holm = holm_adjust(p), bh = bh_adjust(p);
  const std::vector<double> want_holm = {0.03, 0.06, 0.06, 0.02}, want_bh = {0.02, 0.04, 0.04, 0.02};
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(holm[i], want_holm[i], 1e-12) << i;
    EXPECT_NEAR(bh[i], want_bh[i], 1e-12) << i;
  }
}

}  // namespace
}  // namespace dspbench::report
