// The paper's five tables: every cell maps to a reported.csv entry that exists, empty cells
// print --, aggregates pool tasks, captions state the protocol.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/atomic_file.hpp"
#include "report/results_table.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

TEST(PaperTables, FiveTablesWithTheirNames) {
  const auto tables = testing::paper_layout().paper_tables();
  std::vector<std::string> names;
  for (const auto& t : tables) names.push_back(t.name);
  EXPECT_EQ(names, (std::vector<std::string>{"baselines", "noise_types", "filter_modes", "demo_counts", "mixes"}));
}

TEST(PaperTables, EveryPaperKeyIsInReportedCsv) {
  const std::string path = paper_numbers_path();  // shipped in paper/, copied into the build's data directory
  const auto reported = read_reported(path);
  std::map<std::string, int> per_table;
  for (const auto& t : testing::paper_layout().paper_tables())
    for (const auto& c : t.cells) {
      if (c.paper_key.empty()) continue;
      EXPECT_TRUE(reported.count(c.paper_key)) << t.name << ": " << c.paper_key;
      ++per_table[t.name];
    }
  // our methods' cells of each paper table: baselines BC+DSP on 9 tasks + 3 aggregates + overall,
  // noise_types 6 tasks × 12, filter_modes 7 × 6, demo_counts 2 × 5, mixes 7 × 12.
  EXPECT_EQ(per_table["baselines"], 2 * (9 + 3 + 1));
  EXPECT_EQ(per_table["noise_types"], 72);
  EXPECT_EQ(per_table["filter_modes"], 42);
  EXPECT_EQ(per_table["demo_counts"], 10);
  EXPECT_EQ(per_table["mixes"], 84);
}

// Every NeedlePick cell of noise_types: "<Noise>/Perturbed" is dp and "<Noise>/DSP" is online DSP
// at the text's threshold for that noise (strict for trajectory-level types, mean otherwise), all
// at (25,25) under that noise; each of the 6 noises × 2 methods exactly once.
TEST(PaperTables, NoiseTypesColumnsMapToMethods) {
  const auto tables = testing::paper_layout().paper_tables();
  const auto& nt = tables[1];
  ASSERT_EQ(nt.name, "noise_types");
  std::map<std::string, int> seen;
  for (const auto& c : nt.cells) {
    if (c.setting != "NeedlePick") continue;
    ++seen[c.method_label];
    const auto slash = c.method_label.find('/');
    ASSERT_NE(slash, std::string::npos) << c.method_label;
    std::string noise = c.method_label.substr(0, slash);
    std::transform(noise.begin(), noise.end(), noise.begin(), [](unsigned char ch) { return std::tolower(ch); });
    const std::string method = c.method_label.substr(slash + 1);
    EXPECT_EQ(c.noise_of("NeedlePick"), noise) << c.method_label;
    EXPECT_EQ(c.clean, 25) << c.method_label;
    EXPECT_EQ(c.perturbed, 25) << c.method_label;
    if (method == "Perturbed") {
      EXPECT_EQ(c.method, "dp") << c.method_label;
    } else {
      EXPECT_EQ(method, "DSP") << c.method_label;
      EXPECT_EQ(c.method, "dsp") << c.method_label;
      EXPECT_EQ(c.threshold, noise.rfind("type", 0) == 0 ? "strict" : "mean") << c.method_label;  // the text's thresholds
      EXPECT_EQ(c.mode, "online") << c.method_label;
      EXPECT_FALSE(c.filter_clean) << c.method_label;
    }
  }
  std::map<std::string, int> expected;
  for (const std::string noise : {"Gaussian", "Uniform", "Poisson", "Type1", "Type2", "Type3"})
    for (const std::string method : {"Perturbed", "DSP"}) expected[noise + "/" + method] = 1;
  EXPECT_EQ(seen, expected);
}

TEST(PaperTables, AggregatesEmptyCellsBoldAndCaption) {
  const std::string dir = testing::fresh_dir("tables");
  testing::write_fake_results(dir, testing::plausible, 3);
  const auto results = read_results(dir + "/results.csv");
  const auto tables = testing::paper_layout().paper_tables();
  const TableContext ctx = context_from_results("fake", results);
  EXPECT_EQ(ctx.seeds, (std::vector<uint64_t>{1, 2, 3}));
  EXPECT_EQ(ctx.eval_episodes, 20);
  // demo_counts: aggregates over the six manipulation tasks; the fake set has two of them.
  const auto cells = aggregate_table(tables[3], results, {}, 1, 500);
  for (const auto& c : cells) {
    EXPECT_EQ(c.tasks_expected, 6);
    EXPECT_EQ(c.n_tasks, 2);
    EXPECT_EQ(c.runs, 3);
  }
  const std::string latex = table_latex(tables[3], cells, ctx);
  EXPECT_NE(latex.find("\\toprule"), std::string::npos);
  EXPECT_NE(latex.find("\\textbf{"), std::string::npos);
  EXPECT_NE(latex.find("Profile \\texttt{fake}; seeds 1, 2, 3; 20 evaluation episodes"), std::string::npos) << latex;
  EXPECT_NE(latex.find("$^{2/6}$"), std::string::npos);
  // baselines: tasks without runs print --
  const auto b = aggregate_table(tables[0], results, {}, 1, 500);
  const std::string bl = table_latex(tables[0], b, ctx);
  EXPECT_NE(bl.find("ECMReach & -- {\\scriptsize(paper --)}"), std::string::npos) << bl;
  const std::string html = table_html(tables[0], b, ctx);
  EXPECT_NE(html.find("<table class=\"results\" id=\"table-baselines\">"), std::string::npos);
  EXPECT_NE(html.find("<b>"), std::string::npos);
  // the paper's number and the difference
  std::map<std::string, PaperValue> reported = {{reported_key("baselines", "NeedleReach", "BC"), {"0.50", "0.10"}}};
  const auto withp = aggregate_table(tables[0], results, reported, 1, 500);
  const std::string lp = table_latex(tables[0], withp, ctx);
  EXPECT_NE(lp.find("(paper 0.50$\\pm$0.10)}{\\scriptsize$\\,\\Delta$"), std::string::npos) << lp;
  // an aggregate over 2 of its 6 tasks is marked and gets no difference
  reported[reported_key("demo_counts", "BC", "10epi")] = {"0.40", "0.05"};
  const auto partial = aggregate_table(tables[3], results, reported, 1, 500);
  const std::string pl = table_latex(tables[3], partial, ctx);
  EXPECT_NE(pl.find("$^{2/6}$} {\\scriptsize(paper 0.40$\\pm$0.05)} &"), std::string::npos) << pl;
  EXPECT_EQ(pl.find("\\Delta$+"), std::string::npos) << pl;
  EXPECT_EQ(pl.find("\\Delta$-"), std::string::npos) << pl;
  EXPECT_NE(table_html(tables[3], partial, ctx).find("paper 0.40 ±0.05; no Δ (2 of 6 tasks)"), std::string::npos);
  // the caption says what a 3-seed interval is
  EXPECT_NE(latex.find("rests on its 3 seeds, and with 3 or fewer seeds it is the range [min, max] of the runs"),
            std::string::npos) << latex;
}

TEST(PaperTables, NeedleReachTableIsKept) {
  const auto t = testing::paper_table("needle_reach");
  EXPECT_EQ(t.name, "needle_reach");
  EXPECT_EQ(t.cells.size(), 6u);
  EXPECT_EQ(t.cells[2].threshold, "mean");
  EXPECT_EQ(t.cells[2].mode, "online");
}

}  // namespace
}  // namespace dspbench::report
