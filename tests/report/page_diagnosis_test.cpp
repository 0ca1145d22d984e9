// The page's filter-diagnosis section, its tables and figures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "report/page.hpp"
#include "tests/error_text.hpp"
#include "tests/report/diagnosis_fixtures.hpp"

namespace dspbench::report {
namespace {

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

ReportFiles diagnosed_report(const std::string& name, bool gnuplot = true) {
  const std::string dir = testing::fresh_dir(name);
  testing::write_diagnosed_results(dir);
  ReportOptions o;
  o.reps = 200;
  if (!gnuplot) o.gnuplot = "";
  return write_report(dir, "", testing::paper_layout(), o);
}

TEST(PageDiagnosis, ShowsTheFilterDiagnosisOfEveryDspSetting) {
  const ReportFiles r = diagnosed_report("page_diagnosis", false);
  const std::string html = read_file(r.page);
  EXPECT_NE(html.find("<a href=\"#diagnosis\">Filter diagnosis</a>"), std::string::npos);
  EXPECT_NE(html.find("<h2 id=\"diagnosis\">Filter diagnosis</h2>"), std::string::npos);
  // After the figures, before the claims.
  EXPECT_LT(html.find("<h2 id=\"figures\">"), html.find("<h2 id=\"diagnosis\">"));
  EXPECT_LT(html.find("<h2 id=\"diagnosis\">"), html.find("<h2 id=\"claims\">"));
  EXPECT_NE(html.find("AUROC 0.5 = δ is no better than chance at telling perturbed from clean samples"), std::string::npos);
  EXPECT_NE(html.find("<h3>NeedlePick (25,25) gaussian, dsp mean online — 3 runs diagnosed</h3>"), std::string::npos);
  // Window 10 over the 3 seeds: 6 droppable, a third perturbed, AUROC 1, 0, 1; AP 1, (1/5 + 2/6) / 2, 1; γ 0.1;
  // γ recall 1, 0, 1.
  EXPECT_NE(html.find("<tr><td>10</td><td>3</td><td>6</td><td>0.33</td><td>0.67 <small>[0.00–1.00]</small></td><td>0.76 "
                      "<small>[0.27–1.00]</small></td><td>0.1</td><td>0.67 <small>[0.00–1.00]</small></td>"),
            std::string::npos)
      << html.substr(html.find("<h2 id=\"diagnosis\">"), 6000);
  EXPECT_NE(html.find("<td class=\"l\">jaw change (the expert's jaw command changes sign)</td><td>6</td><td>6</td><td>1.00</td>"
                      "<td>0.25</td><td>1.00</td><td>4.00</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>4 (jaw)</td><td>0.89</td><td>1.00</td><td>1.12</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"l\">D̃, perturbed samples</td><td>2</td>"), std::string::npos);
  EXPECT_NE(html.find("gnuplot was not found when this page was made: no diagnosis figures"), std::string::npos);
  // The CSV tables, sealed like the page's other tables.
  const std::string tables = std::filesystem::path(r.page).parent_path().string() + "/tables/";
  const std::string windows = file_format::read_sealed(tables + "filter_diagnosis.csv", "table");
  EXPECT_EQ(std::count(windows.begin(), windows.end(), '\n'), 3);  // header, steps 10 and 20
  EXPECT_NE(windows.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,3,10,3,6,6,6,"), std::string::npos) << windows;
  const std::string drops = file_format::read_sealed(tables + "filter_diagnosis_drops.csv", "table");
  EXPECT_NE(drops.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,3,event,jaw_change,,6,6,1,0.25,1,4\n"), std::string::npos)
      << drops;
  EXPECT_NE(std::find(r.files.begin(), r.files.end(), tables + "filter_diagnosis.csv"), r.files.end());
}

TEST(PageDiagnosis, DrawsTheDeltaHistogramAndTheDropRateByStep) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const ReportFiles r = diagnosed_report("page_diagnosis_figures");
  const std::string html = read_file(r.page);
  const std::string fig = std::filesystem::path(r.page).parent_path().string() + "/figures/";
  for (const std::string f : {"diagnosis_0_delta", "diagnosis_0_drops"}) {
    EXPECT_TRUE(file_exists(fig + f + ".png")) << f;
    EXPECT_TRUE(file_exists(fig + f + ".pdf")) << f;
    EXPECT_NE(html.find("<img src=\"figures/" + f + ".png\""), std::string::npos) << f;
  }
  const std::string script = file_format::read_sealed(fig + "diagnosis_0_delta.gp", "report");
  EXPECT_NE(script.find("set title 'NeedlePick (25,25) gaussian, dsp mean online: log10 δ in the last window'"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("set arrow from -1.0000, graph 0"), std::string::npos) << script;  // log10 of γ = 0.1
  // The histogram's data: the 6 D samples (two per run, δ 0.012) all in the bin centred on −1.875.
  const std::string dat = file_format::read_sealed(fig + "diagnosis_0_delta.dat", "report");
  EXPECT_NE(dat.find("\n-1.875 1.000000 "), std::string::npos) << dat;
  const std::string drops = file_format::read_sealed(fig + "diagnosis_0_drops.dat", "report");
  EXPECT_NE(drops.find("\n1 6 6 1.000000\n"), std::string::npos) << drops;
}

TEST(PageDiagnosis, CellsWrittenBeforeTheDiagnosisAreSaidToHaveNone) {
  const std::string dir = testing::fresh_dir("page_diagnosis_before");
  testing::write_fake_results(dir, testing::plausible, 2, {"NeedlePick"});  // no method_logs column
  ReportOptions o;
  o.reps = 200;
  o.gnuplot = "";
  const std::string html = read_file(write_report(dir, "", testing::paper_layout(), o).page);
  EXPECT_NE(html.find("<h3>NeedlePick (25,25) gaussian, dsp mean online — 0 runs diagnosed</h3>\n<p class=\"note\">2 runs: no "
                      "diagnosis (cells written before dspbench had one).</p>"),
            std::string::npos);
  EXPECT_EQ(html.find("<table class=\"diagnosis\">"), std::string::npos);
  EXPECT_EQ(html.find("class=\"best\""), std::string::npos);  // and no curves: no best checkpoint
}

TEST(PageDiagnosis, ADamagedDiagnosisWritesNothing) {
  const std::string dir = testing::fresh_dir("page_diagnosis_damaged");
  testing::write_diagnosed_results(dir);
  const std::string path = dir + "/cells/" + testing::hash_of({"NeedlePick", "dsp", "gaussian", "mean", "online", 25, 25, 2}) +
                           ".diagnosis.csv";
  ASSERT_TRUE(file_exists(path));
  std::filesystem::remove(path);
  EXPECT_EQ(dspbench::testing::error_text([&] { write_report(dir, "", testing::paper_layout()); }),
            "filter diagnosis '" + path + "' of result " +
                testing::hash_of({"NeedlePick", "dsp", "gaussian", "mean", "online", 25, 25, 2}) +
                " is missing; rerun dspbench sweep to recompute the cell");
  EXPECT_FALSE(std::filesystem::exists(dir + "/report"));
}

}  // namespace
}  // namespace dspbench::report
