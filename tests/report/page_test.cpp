// The report page: every table and figure is written; claims get verdicts; headless Chromium
// (when installed) renders every table and image.
#include "report/page.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

ReportFiles make_report(const std::string& name, ReportOptions o = {}) {
  const std::string dir = testing::fresh_dir(name);
  testing::write_fake_results(dir, testing::plausible, 5);
  o.reps = 500;
  return write_report(dir, "", testing::paper_layout(), o);
}

TEST(ReportPage, WritesTablesClaimsAndPage) {
  const ReportFiles r = make_report("page");
  EXPECT_EQ(r.tables, 6);  // needle_reach + the paper's five
  for (const std::string t : {"needle_reach", "baselines", "noise_types", "filter_modes", "demo_counts", "mixes"}) {
    const std::string base = std::filesystem::path(r.page).parent_path().string() + "/tables/" + t;
    EXPECT_TRUE(file_exists(base + ".csv")) << base;
    EXPECT_TRUE(file_exists(base + ".tex")) << base;
  }
  const std::string html = read_file(r.page);
  EXPECT_NE(html.find("profile <code>fake</code>"), std::string::npos);  // from the profile.name column
  EXPECT_NE(html.find("id=\"table-mixes\""), std::string::npos);
  EXPECT_NE(html.find("id=\"provenance\""), std::string::npos);
  EXPECT_NE(html.find("noise_types prints 0.96"), std::string::npos);
  if (have_gnuplot()) {
    EXPECT_EQ(r.figures, 10);  // filter × 2 tasks, thresholds × 2, demo counts, a profile per paper table
    for (const std::string f : {"filter_NeedlePick", "thresholds_NeedlePick", "demo_counts", "profiles_noise_types",
                                "profiles_filter_modes", "profiles_baselines"}) {
      EXPECT_TRUE(file_exists(std::filesystem::path(r.page).parent_path().string() + "/figures/" + f + ".png")) << f;
      EXPECT_TRUE(file_exists(std::filesystem::path(r.page).parent_path().string() + "/figures/" + f + ".pdf")) << f;
      EXPECT_NE(html.find("src=\"figures/" + f + ".png\""), std::string::npos) << f;
    }
  }
}

// A committed page names no path of the machine that made it: the results by their place beside
// the page, the paper's numbers by their place in the data directory, with their digest.
TEST(ReportPage, NamesItsInputsWithoutTheMachinesPaths) {
  const ReportFiles r = make_report("page_paths");
  const std::string html = read_file(r.page);
  const std::string dir = std::filesystem::path(r.page).parent_path().parent_path().string();
  EXPECT_EQ(html.find(dir), std::string::npos) << "the page names its results directory " << dir;
  EXPECT_NE(html.find("../results.csv: "), std::string::npos);
  EXPECT_NE(html.find("&lt;data directory&gt;/paper/reported.csv (fnv1a64 "), std::string::npos);
}

TEST(ReportPage, MissingGnuplotSkipsFiguresWithAMessage) {
  ReportOptions o;
  o.gnuplot = "/nonexistent/gnuplot";
  const ReportFiles r = make_report("page_nognuplot", o);
  EXPECT_EQ(r.figures, 0);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("gnuplot not found ('/nonexistent/gnuplot'): figures skipped"), std::string::npos) << r.notes[0];
  EXPECT_NE(read_file(r.page).find("gnuplot was not found"), std::string::npos);
}

TEST(ReportPage, ProfilesDrawEveryMethodOverTheSameStrata) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const ReportFiles r = make_report("page_profiles");
  const std::string fig = std::filesystem::path(r.page).parent_path().string() + "/figures/";
  // filter_modes: Perturbed, DSP offline, DSP online, each over NeedleReach/NeedlePick × Gaussian/Type 1.
  const std::string dat = read_file(fig + "profiles_filter_modes.dat");
  EXPECT_NE(dat.find("# Perturbed (5 runs x 4 strata)"), std::string::npos) << dat;
  EXPECT_NE(dat.find("# DSP offline (5 runs x 4 strata)"), std::string::npos) << dat;
  EXPECT_NE(dat.find("# DSP (5 runs x 4 strata)"), std::string::npos) << dat;
  // baselines: BC and DSP over the two tasks' 100-clean cells only
  EXPECT_NE(read_file(fig + "profiles_baselines.dat").find("# BC (5 runs x 2 strata)"), std::string::npos);
}

// Opens the page in headless Chromium and reads back what the page's own check found.
TEST(ReportPage, RendersInHeadlessChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (!std::filesystem::exists(chromium)) GTEST_SKIP() << chromium << " is not installed (apt-get install chromium)";
  const ReportFiles r = make_report("page_chromium");
  const std::string profile = testing::fresh_dir("chromium_profile");
  const std::string dom = profile + "/dom.html";
  const std::string cmd = std::string(chromium) +
                          " --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update"
                          " --disable-sync --no-first-run --user-data-dir=" + profile +
                          " --virtual-time-budget=10000 --dump-dom file://" + r.page + " > " + dom + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = read_file(dom);
  const std::string expect = "rendered: images " + std::to_string(r.figures) + "/" + std::to_string(r.figures) + ", tables " +
                             std::to_string(r.tables) + "/" + std::to_string(r.tables);
  EXPECT_NE(text.find(expect), std::string::npos) << "expected '" << expect << "' in the rendered DOM";
}

}  // namespace
}  // namespace dspbench::report
