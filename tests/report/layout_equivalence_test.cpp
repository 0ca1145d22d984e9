// TEMPORARY (the equivalence check of the grid-declared layouts): the former hand-written TableSpecs: which result cells fill which (row, column), and the
// reported.csv key of the paper's own value beside each.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "report/results_table.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report::legacy {
TableSpec needle_reach_table();
std::vector<TableSpec> paper_tables();
const std::map<std::string, std::string>& trajectory_noise_by_task();
const std::vector<std::pair<std::string, std::vector<std::string>>>& task_categories();
}

namespace dspbench::report::legacy {

TableSpec needle_reach_table() {
  TableSpec t;
  t.name = "needle_reach";
  t.caption =
      "NeedleReach success rate: IQM over seeds with a stratified-bootstrap 95\\% percentile CI in brackets "
      "(rliable's definitions); the paper's value in parentheses. Perturbed is the diffusion policy on the "
      "unfiltered mix; DSP uses the online $\\hat\\mu$ filter.";
  const std::string clean100 = "N=100 clean";
  const std::string gauss = "(25,25) Gaussian";
  t.cells = {
      {clean100, "BC", "NeedleReach", "bc", "none", 100, 0, reported_key("baselines", "NeedleReach", "BC"), ""},
      {clean100, "Perturbed", "NeedleReach", "dp", "none", 100, 0, "", "the paper has no DP column on clean data"},
      {clean100, "DSP", "NeedleReach", "dsp", "none", 100, 0, reported_key("baselines", "NeedleReach", "DSP"), ""},
      {gauss, "BC", "NeedleReach", "bc", "gaussian", 25, 25, "", "the paper reports no BC on mixed data"},
      {gauss, "Perturbed", "NeedleReach", "dp", "gaussian", 25, 25,
       reported_key("noise_types", "NeedleReach", "Gaussian/Perturbed"),
       "filter_modes and mixes print 0.10 for the same setting"},
      {gauss, "DSP", "NeedleReach", "dsp", "gaussian", 25, 25, reported_key("noise_types", "NeedleReach", "Gaussian/DSP"),
       "mixes prints 0.99"},
  };
  return t;
}

const std::vector<std::pair<std::string, std::vector<std::string>>>& task_categories() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> groups = {
      {"ECM", {"ECMReach", "MisOrient", "StaticTrack"}},
      {"PSM", {"NeedleReach", "GauzeRetrieve", "NeedlePick", "PegTransfer"}},
      {"Bi-PSM", {"NeedleRegrasp", "BiPegTransfer"}},
  };
  return groups;
}

namespace {
// The six PSM + Bi-PSM tasks of tables 2-5, with their categories.
std::vector<std::pair<std::string, std::string>> manipulation_tasks() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [cat, tasks] : task_categories())
    if (cat != "ECM")
      for (const auto& t : tasks) out.emplace_back(cat, t);
  return out;
}
std::vector<std::string> manipulation_task_names() {
  std::vector<std::string> out;
  for (const auto& [cat, t] : manipulation_tasks()) out.push_back(t);
  return out;
}
bool trajectory_noise(const std::string& noise) { return noise.rfind("type", 0) == 0; }
// The text's thresholds: μ̂ for action-level, μ̂−σ̂ (strict) for trajectory-level noise.
std::string threshold_for(const std::string& noise) { return trajectory_noise(noise) ? "strict" : "mean"; }

TableCell make_cell(const std::string& row, const std::string& column, const std::string& category,
                    const std::string& task, const std::vector<std::string>& aggregate, const std::string& method,
                    const std::string& noise, int clean, int perturbed, const std::string& paper_key,
                    const std::string& mode = "online") {
  TableCell c;
  c.setting = row;
  c.method_label = column;
  c.category = category;
  c.task = task;
  c.tasks = aggregate;
  c.method = method;
  c.noise = noise;
  c.clean = clean;
  c.perturbed = perturbed;
  c.paper_key = paper_key;
  c.threshold = threshold_for(noise);
  c.mode = mode;
  return c;
}

constexpr const char* kActionNoise = "gaussian";  // the paper's action-level column in tables 3 and 5
constexpr const char* kTrajectoryNoise = "type1";  // the paper does not say which type; see trajectory_noise_by_task

// The trajectory-level columns of filter_modes and mixes at (25,25) print, for five tasks, the
// value and ± of noise_types' Type 1, and for PegTransfer those of Type 2 (0.83 ± .10 and
// 0.61 ± .09; Type 1 is 0.69 ± .06 and 0.85 ± .02), so PegTransfer is compared with Type 2 runs.
// grids/paper.toml declares the same (trajectory_type); a test checks that the two agree.
TableCell with_trajectory_types(TableCell c) {
  if (c.noise == kTrajectoryNoise) c.task_noise = trajectory_noise_by_task();
  return c;
}

TableSpec baselines_table() {
  TableSpec t;
  t.name = "baselines";
  t.caption =
      "Success rate with 100 clean demonstrations (the paper's Table ``comparing with baselines''), for the methods "
      "the suite runs (BC, DSP with the online $\\hat\\mu$ filter; with clean data only the filter sees no perturbed "
      "samples). Aggregates pool runs $\\times$ tasks; a superscript k/n marks an aggregate over the k of n tasks that "
      "have runs.";
  std::vector<std::string> all;
  for (const auto& [cat, tasks] : task_categories()) {
    for (const auto& task : tasks) {
      all.push_back(task);
      for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
        t.cells.push_back(make_cell(task, label, cat, task, {}, method, "none", 100, 0,
                                    reported_key("baselines", task, label)));
    }
    const std::string agg = cat == "Bi-PSM" ? "Aggregate-BiPSM" : "Aggregate-" + cat;
    for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
      t.cells.push_back(make_cell(agg, label, cat, "", tasks, method, "none", 100, 0, reported_key("baselines", agg, label)));
  }
  for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
    t.cells.push_back(make_cell("Overall", label, "All", "", all, method, "none", 100, 0,
                                reported_key("baselines", "Overall", label)));
  return t;
}

TableSpec noise_types_table() {
  TableSpec t;
  t.name = "noise_types";
  t.caption =
      "Success rate under each perturbation with $(N,\\tilde N)=(25,25)$ (the paper's Table ``noise\\_imperfect''). "
      "Perturbed = diffusion policy on the unfiltered mix; DSP online, threshold $\\hat\\mu$ for action-level "
      "(Gaussian, Poisson, Uniform) and $\\hat\\mu-\\hat\\sigma$ for trajectory-level (Type 1-3) noise. The Aggregate "
      "row is ours (the paper prints none).";
  const std::vector<std::pair<std::string, std::string>> noises = {{"Gaussian", "gaussian"}, {"Poisson", "poisson"},
                                                                   {"Uniform", "uniform"},   {"Type1", "type1"},
                                                                   {"Type2", "type2"},       {"Type3", "type3"}};
  auto rows = manipulation_tasks();
  for (const auto& [cat, task] : rows)
    for (const auto& [label, noise] : noises)
      for (const auto& [m, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}}) {
        const std::string col = label + "/" + m;
        TableCell c = make_cell(task, col, cat, task, {}, method, noise, 25, 25, reported_key("noise_types", task, col));
        if (task == "NeedleReach" && col == "Gaussian/Perturbed")
          c.paper_note = "filter_modes and mixes print 0.10 for the same setting";
        t.cells.push_back(c);
      }
  for (const auto& [label, noise] : noises)
    for (const auto& [m, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}})
      t.cells.push_back(make_cell("Aggregate", label + "/" + m, "All", "", manipulation_task_names(), method, noise, 25,
                                  25, ""));
  return t;
}

TableSpec filter_modes_table() {
  TableSpec t;
  t.name = "filter_modes";
  t.caption =
      "Offline against online filtering with $(N,\\tilde N)=(25,25)$ (the paper's Table ``offline\\_and\\_online''). "
      "Action-level = Gaussian noise with threshold $\\hat\\mu$; trajectory-level = Type 1 (Type 2 for PegTransfer, "
      "whose printed values are noise\\_types' Type 2) with $\\hat\\mu-\\hat\\sigma$ (the paper does not name the type).";
  std::vector<TableCell> cells;
  auto add = [&](const std::string& row, const std::string& cat, const std::string& task,
                 const std::vector<std::string>& agg) {
    for (const auto& [level, noise] : {std::pair{"Action", kActionNoise}, {"Trajectory", kTrajectoryNoise}}) {
      const std::string l = level;
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Perturbed", cat, task, agg, "dp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Perturbed"))));
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Offline", cat, task, agg, "dsp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Offline"), "offline")));
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Online", cat, task, agg, "dsp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Online"), "online")));
    }
  };
  for (const auto& [cat, task] : manipulation_tasks()) add(task, cat, task, {});
  add("Aggregate", "All", "", manipulation_task_names());
  for (auto& c : t.cells) {
    if (c.setting == "NeedleReach" && c.method_label == "Action/Perturbed")
      c.paper_note = "noise_types prints 0.96 for what reads as the same setting";
    if (c.setting == "GauzeRetrieve" && c.method_label.rfind("Action/", 0) == 0)
      c.paper_note = "the paper prints 0.73 for Perturbed, offline and online alike";
  }
  return t;
}

TableSpec demo_counts_table() {
  TableSpec t;
  t.name = "demo_counts";
  t.bold_per_column = true;
  t.caption =
      "Success rate against the number of clean demonstrations (the paper's Table ``different\\_num\\_of\\_demos''), "
      "aggregated over the PSM and Bi-PSM tasks; no perturbed data. The best value per column is in bold.";
  for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
    for (int n : {10, 25, 50, 75, 100}) {
      const std::string col = std::to_string(n) + "epi";
      t.cells.push_back(make_cell(label, col, "", "", manipulation_task_names(), method, "none", n, 0,
                                  reported_key("demo_counts", label, col)));
    }
  return t;
}

TableSpec mixes_table() {
  TableSpec t;
  t.name = "mixes";
  t.caption =
      "Success rate for three mixes $(N,\\tilde N)$ of clean and perturbed episodes (the paper's Table "
      "``noisy\\_ratio\\_comparison''). Action-level = Gaussian, threshold $\\hat\\mu$; trajectory-level = Type 1 "
      "(Type 2 for PegTransfer, as the paper's (25,25) values show), $\\hat\\mu-\\hat\\sigma$; DSP online.";
  const std::vector<std::pair<int, int>> mixes = {{15, 15}, {25, 25}, {15, 35}};
  auto add = [&](const std::string& row, const std::string& cat, const std::string& task,
                 const std::vector<std::string>& agg) {
    for (const auto& [level, noise] : {std::pair{"Action", kActionNoise}, {"Trajectory", kTrajectoryNoise}})
      for (const auto& [n, m] : mixes)
        for (const auto& [label, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}}) {
          const std::string col = std::string(level) + "/(" + std::to_string(n) + "," + std::to_string(m) + ")/" + label;
          TableCell c =
              with_trajectory_types(make_cell(row, col, cat, task, agg, method, noise, n, m, reported_key("mixes", row, col)));
          if (row == "NeedleReach" && col == "Action/(25,25)/Perturbed")
            c.paper_note = "noise_types prints 0.96 for what reads as the same setting";
          t.cells.push_back(c);
        }
  };
  for (const auto& [cat, task] : manipulation_tasks()) add(task, cat, task, {});
  add("Aggregate", "All", "", manipulation_task_names());
  return t;
}
}  // namespace

const std::map<std::string, std::string>& trajectory_noise_by_task() {
  static const std::map<std::string, std::string> types = {{"PegTransfer", "type2"}};
  return types;
}

std::vector<TableSpec> paper_tables() {
  return {baselines_table(), noise_types_table(), filter_modes_table(), demo_counts_table(), mixes_table()};
}

}  // namespace dspbench::report::legacy

namespace dspbench::report {
namespace {

void expect_same(const TableSpec& a, const TableSpec& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.caption, b.caption) << a.name;
  EXPECT_EQ(a.bold_per_column, b.bold_per_column) << a.name;
  ASSERT_EQ(a.cells.size(), b.cells.size()) << a.name;
  for (size_t i = 0; i < a.cells.size(); ++i) {
    const TableCell& x = a.cells[i];
    const TableCell& y = b.cells[i];
    const std::string at = a.name + " cell " + std::to_string(i) + " (" + x.setting + " / " + x.method_label + ")";
    EXPECT_EQ(x.setting, y.setting) << at;
    EXPECT_EQ(x.method_label, y.method_label) << at;
    EXPECT_EQ(x.task, y.task) << at;
    EXPECT_EQ(x.method, y.method) << at;
    EXPECT_EQ(x.noise, y.noise) << at;
    EXPECT_EQ(x.clean, y.clean) << at;
    EXPECT_EQ(x.perturbed, y.perturbed) << at;
    EXPECT_EQ(x.paper_key, y.paper_key) << at;
    EXPECT_EQ(x.paper_note, y.paper_note) << at;
    EXPECT_EQ(x.tasks, y.tasks) << at;
    EXPECT_EQ(x.category, y.category) << at;
    EXPECT_EQ(x.task_noise, y.task_noise) << at;
    if (x.method == "dsp") {
      EXPECT_EQ(x.threshold, y.threshold) << at;
      EXPECT_EQ(x.mode, y.mode) << at;
      EXPECT_EQ(x.filter_clean, y.filter_clean) << at;
    }
  }
}

TEST(LayoutEquivalence, GridDeclaredTablesEqualTheFormerHandWrittenOnes) {
  const auto& layout = testing::paper_layout();
  std::vector<TableSpec> old = legacy::paper_tables();
  old.insert(old.begin(), legacy::needle_reach_table());
  ASSERT_EQ(layout.tables.size(), old.size());
  for (size_t i = 0; i < old.size(); ++i) expect_same(old[i], layout.tables[i]);
  std::vector<std::string> paper;
  for (const auto& t : layout.paper_tables()) paper.push_back(t.name);
  EXPECT_EQ(paper, (std::vector<std::string>{"baselines", "noise_types", "filter_modes", "demo_counts", "mixes"}));
}

}  // namespace
}  // namespace dspbench::report
