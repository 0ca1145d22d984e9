#include "report/results_table.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "tests/error_text.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("dspbench_table_" + name);
  file_format::write_sealed(path.string(), "results", text);  // as the harness writes results
  return path.string();
}

const char* kHeader = "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,extra\n";

TEST(ResultsTable, AggregatesSeedsWithIqmAndPutsThePaperBeside) {
  std::string csv = kHeader;
  // DSP on 100 clean: 5 seeds → IQM is the mean of the middle three (0.8, 0.9, 1.0).
  for (auto [seed, score] : {std::pair{1, 0.2}, {2, 0.8}, {3, 0.9}, {4, 1.0}, {5, 1.0}})
    csv += "NeedleReach,dsp,100,0,none,mean,online," + std::to_string(seed) + "," + std::to_string(score) + ",ok,x\n";
  // A failed run counts as 0, not dropped.
  csv += "NeedleReach,bc,100,0,none,none,none,1,0.9,failed,x\n";
  csv += "NeedleReach,bc,100,0,none,none,none,2,1.0,ok,x\n";
  const auto results = read_results(write_temp("results.csv", csv));
  ASSERT_EQ(results.size(), 7u);
  std::map<std::string, PaperValue> reported = {{reported_key("baselines", "NeedleReach", "DSP"), {"1.00", "0.01"}},
                                                {reported_key("baselines", "NeedleReach", "BC"), {"1.00", "0.00"}}};
  const auto cells = aggregate_table(testing::paper_table("needle_reach"), results, reported, 1, 2000);
  ASSERT_EQ(cells.size(), 6u);
  const AggregatedCell& bc = cells[0];
  const AggregatedCell& dsp = cells[2];
  EXPECT_EQ(dsp.runs, 5);
  EXPECT_NEAR(dsp.iqm, (0.8 + 0.9 + 1.0) / 3, 1e-12);
  EXPECT_LE(dsp.ci_low, dsp.iqm);
  EXPECT_GE(dsp.ci_high, dsp.iqm);
  EXPECT_TRUE(dsp.has_paper);
  EXPECT_DOUBLE_EQ(dsp.paper, 1.0);
  EXPECT_EQ(bc.runs, 2);
  EXPECT_NEAR(bc.iqm, 0.5, 1e-12);  // (0 + 1) / 2: the failed seed is a 0
  EXPECT_EQ(bc.failed, 1);          // ... and the table says so
  EXPECT_EQ(dsp.failed, 0);
  EXPECT_EQ(cells[1].runs, 0);      // no dp rows: an empty cell, printed as --
  const std::string latex = table_latex(testing::paper_table("needle_reach"), cells, "test");
  EXPECT_NE(latex.find("\\toprule"), std::string::npos);
  EXPECT_NE(latex.find("\\textbf{0.90}"), std::string::npos) << latex;
  EXPECT_NE(latex.find("(paper 1.00$\\pm$0.01)"), std::string::npos) << latex;  // the paper's ± is printed
  EXPECT_NE(latex.find("1 failed run counted as 0 here."), std::string::npos) << latex;
  EXPECT_NE(table_csv(cells).find(",n_failed,stage2_kept_fraction,stage2_perturbed_kept_fraction,stage2_threshold,mark\n"),
            std::string::npos);
  const std::string table = table_csv(cells);
  EXPECT_NE(table.find("DSP,NeedleReach,"), std::string::npos);
}

// The artefact CSV, the paper tables and the report page aggregate the same cell in different
// tables under different labels; each must print the same interval.
TEST(ResultsTable, ACellHasTheSameIntervalInEveryTable) {
  std::string csv = kHeader;
  for (int seed = 1; seed <= 10; ++seed)  // ten distinct scores: a bootstrap interval that moves with the stream
    csv += "NeedleReach,dsp,100,0,none,mean,online," + std::to_string(seed) + "," + std::to_string(0.09 * seed) + ",ok,x\n";
  const auto results = read_results(write_temp("same_interval.csv", csv));
  TableSpec first, second;
  first.name = "one";
  second.name = "another";
  TableCell cell;
  cell.task = "NeedleReach";
  cell.method = "dsp";
  cell.noise = "none";
  cell.clean = 100;
  cell.setting = "N=100, clean";
  cell.method_label = "DSP";
  first.cells = {cell};
  cell.setting = "(100,0) clean";
  cell.method_label = "DSP (online)";
  TableCell other_mode = cell;
  other_mode.mode = "offline";  // matches no row
  second.cells = {other_mode, cell};
  const auto a = aggregate_table(first, results, {}, 7, 300);
  const auto b = aggregate_table(second, results, {}, 7, 300);
  ASSERT_EQ(a[0].runs, 10);
  EXPECT_EQ(b[0].runs, 0);
  EXPECT_EQ(a[0].ci_low, b[1].ci_low);
  EXPECT_EQ(a[0].ci_high, b[1].ci_high);
  EXPECT_LT(a[0].ci_low, a[0].ci_high);
  // Another root seed gives another stream (the interval is not a constant).
  const auto c = aggregate_table(first, results, {}, 8, 300);
  EXPECT_TRUE(c[0].ci_low != a[0].ci_low || c[0].ci_high != a[0].ci_high);
}

// A DSP cell whose runs kept under 1 % of their stage-2 samples is the stage-1 policy under another
// name; one that kept under 1 % of D̃'s samples is DSP trained on D alone. Both are marked, in the
// CSV, the LaTeX (with the caption saying what the mark means) and the HTML, and only those.
TEST(ResultsTable, CellsWhoseStage2KeptAlmostNothingAreMarked) {
  std::string csv =
      "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,filter_clean,stage2_kept_fraction,"
      "stage2_perturbed_kept_fraction,stage2_threshold_mean\n";
  for (int seed = 1; seed <= 3; ++seed) {
    const std::string s = std::to_string(seed);
    csv += "NeedleReach,dsp,25,25,gaussian,mean,online," + s + ",0.5,ok,false,0.7500,0.5000,0.1\n";        // normal
    csv += "NeedleReach,dsp,25,25,gaussian,strict,online," + s + ",0.4,ok,false,0.5100,0.0000,-1.15\n";    // no D̃
    csv += "NeedleReach,dsp,25,25,gaussian,strict,online," + s + ",0.3,ok,true,0.0050,0.0000,-1.15\n";     // nothing
    csv += "NeedleReach,dsp,25,25,gaussian,loose,online," + s + ",0.3,ok,true,0.0100,0.0100,0.2\n";        // 1 %: kept
  }
  const auto results = read_results(write_temp("marks.csv", csv));
  TableSpec spec;
  spec.name = "marks";
  spec.caption = "marks";
  auto cell = [](const std::string& threshold, bool filter_clean) {
    TableCell c;
    c.task = "NeedleReach";
    c.method = "dsp";
    c.noise = "gaussian";
    c.clean = c.perturbed = 25;
    c.threshold = threshold;
    c.filter_clean = filter_clean;
    c.setting = "(25,25) gaussian";
    c.method_label = threshold + (filter_clean ? " clean too" : "");
    return c;
  };
  spec.cells = {cell("mean", false), cell("strict", false), cell("strict", true), cell("loose", true)};
  const auto cells = aggregate_table(spec, results, {}, 1, 200);
  ASSERT_EQ(cells.size(), 4u);
  for (const auto& a : cells) EXPECT_EQ(a.runs, 3) << a.cell.method_label;  // filter_clean picks the rows
  EXPECT_EQ(cells[0].mark, "");
  EXPECT_EQ(cells[1].mark, "the filter kept no perturbed data (DSP trained on D alone)");
  EXPECT_EQ(cells[2].mark, "stage 2 saw no data");
  EXPECT_EQ(cells[3].mark, "");  // exactly 1 % is not under 1 %
  EXPECT_NEAR(cells[2].stage2_threshold, -1.15, 1e-12);
  const std::string table = table_csv(cells);
  EXPECT_NE(table.find(",\"stage 2 saw no data\"\n"), std::string::npos) << table;
  EXPECT_EQ(table.find("saw no data"), table.rfind("saw no data"));
  const std::string latex = table_latex(spec, cells, "test");
  EXPECT_NE(latex.find("$^{\\ddagger}$ stage 2 saw no data: its runs kept under 1\\% of their stage-2 samples."),
            std::string::npos) << latex;
  EXPECT_NE(latex.find("$^{\\dagger}$ the filter kept no perturbed data"), std::string::npos) << latex;
  // The claim check and the page name each collapse with its kept fractions and γ.
  const auto collapses = filter_collapses(results);
  ASSERT_EQ(collapses.size(), 2u);
  EXPECT_EQ(collapses[0],
            "DSP NeedleReach, gaussian (25,25), strict, online: the filter kept no perturbed data (DSP trained on D alone) — "
            "over 3 runs stage 2 kept 51.00 % of its samples and 0.00 % of D̃'s; mean γ -1.1500.");
  EXPECT_NE(collapses[1].find("strict, online, D filtered too: stage 2 saw no data — over 3 runs stage 2 kept 0.50 %"),
            std::string::npos) << collapses[1];
  TableContext context;
  context.profile = "test";
  const std::string html = table_html(spec, cells, context);
  EXPECT_NE(html.find("stage 2 saw no data (stage 2 kept 0.50 % of its samples, 0.00 % of D̃'s; mean γ -1.150000)"),
            std::string::npos) << html;
}

TEST(ResultsTable, BadFilesAreNamed) {
  try {
    read_results("/nonexistent/results.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read results '/nonexistent/results.csv': no such file");
  }
  const std::string path = write_temp("bad.csv", std::string(kHeader) + "NeedleReach,dsp,1,0,none,mean,online,1,1.7,ok,x\n");
  try {
    read_results(path);
    FAIL();
  } catch (const Error& e) {
    // line 2 of the plain CSV (its sidecar adds no line)
    EXPECT_NE(std::string(e.what()).find(path + ":2: success_rate 1.7 is not in [0, 1]"), std::string::npos) << e.what();
  }
  // Sealed in line, as before sidecars: the header line shifts the row to line 3.
  const std::string older = std::filesystem::path(path).replace_filename("dspbench_table_older.csv").string();
  write_file_atomically(older, file_format::seal("results", read_file(path), older));
  EXPECT_NE(dspbench::testing::error_text([&] { read_results(older); }).find(older + ":3: success_rate 1.7"), std::string::npos);
}

TEST(ResultsTable, ReadsThePapersNumbers) {
  const std::string path = paper_numbers_path();  // shipped in paper/, copied into the build's data directory
  const auto reported = read_reported(path);
  EXPECT_EQ(reported.at(reported_key("noise_types", "NeedleReach", "Gaussian/Perturbed")).value, "0.96");
  EXPECT_EQ(reported.at(reported_key("mixes", "NeedleReach", "Action/(25,25)/Perturbed")).value, "0.10");
}

}  // namespace
}  // namespace dspbench::report
