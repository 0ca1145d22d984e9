// The page draws the figures and checks the claims its layout declares, and nothing else: the
// declared parameters choose the cells.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "core/atomic_file.hpp"
#include "report/claims.hpp"
#include "report/page.hpp"
#include "tests/error_text.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

const std::string kArtefact =
    "[[artefact]]\nname = \"a\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n  mixes = [[4, 0]]\n  methods = [\"bc\"]\n";

ReportLayout layout_of(const std::string& sections) { return report_layout(parse_grid(kArtefact + sections, "g.toml")); }

// A results directory of the fixtures (NeedleReach, NeedlePick) and its page under `layout`.
ReportFiles page_of(const std::string& name, const ReportLayout& layout, std::string* dir_out = nullptr) {
  const std::string dir = testing::fresh_dir(name);
  testing::write_fake_results(dir, testing::plausible, 3);
  ReportOptions o;
  o.reps = 200;
  if (dir_out) *dir_out = dir;
  return write_report(dir, "", layout, o);
}

// The lines of a sealed report file's body that are not comments.
std::vector<std::string> data_lines(const std::string& path) {
  std::istringstream in(file_format::read_sealed(path, "report"));
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') out.push_back(line);
  return out;
}

TEST(ReportDeclarations, ALayoutWithoutFiguresOrClaimsGetsNone) {
  ReportLayout layout = testing::paper_layout();
  layout.figures.clear();
  layout.claims.clear();
  std::string dir;
  const ReportFiles r = page_of("declared_none", layout, &dir);
  EXPECT_EQ(r.figures, 0);
  EXPECT_EQ(r.tables, 6);
  const std::string md = read_file(dir + "/report/claims.md");
  EXPECT_EQ(md.find("success-rate gain"), std::string::npos) << md;
  const std::string html = read_file(r.page);
  EXPECT_EQ(html.find("<figure"), std::string::npos);
  EXPECT_EQ(html.find("<td class=\"l\">+31 %"), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_empty(dir + "/report/figures"));
}

TEST(ReportDeclarations, AThresholdsFigureDrawsTheDeclaredBars) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const ReportLayout layout = layout_of(R"(
[[figure]]
kind = "thresholds"
name = "two_{task}"
tasks = ["NeedlePick", "BiPegTransfer"]
noises = ["type1"]
method = "dsp"
mix = [25, 25]
thresholds = ["otsu", "mean"]
caption = "two bars"
)");
  std::string dir;
  const ReportFiles r = page_of("declared_thresholds", layout, &dir);
  EXPECT_EQ(r.figures, 1);
  const std::string fig = dir + "/report/figures/";
  const auto rows = data_lines(fig + "two_NeedlePick.dat");
  ASSERT_EQ(rows.size(), 2u);  // one bar per declared threshold, in order
  EXPECT_EQ(rows[0].rfind("0 otsu ", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("1 mean ", 0), 0u) << rows[1];
  EXPECT_NE(read_file(fig + "two_NeedlePick.dat").find("# threshold type1_iqm lo hi type1_kept type1_dtilde_kept"),
            std::string::npos);
  const std::string gp = file_format::read_sealed(fig + "two_NeedlePick.gp", "report");
  EXPECT_NE(gp.find("plot 'two_NeedlePick.dat' using 3:4:5:xtic(2) title 'trajectory (Type 1)'\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("NeedlePick: thresholds, (25,25), online"), std::string::npos) << gp;  // no strict_var: no note of it
  const std::string html = read_file(r.page);
  EXPECT_NE(html.find("two bars"), std::string::npos);
  EXPECT_NE(html.find("two_BiPegTransfer: no DSP runs at (25,25) with the thresholds on BiPegTransfer"), std::string::npos);
}

TEST(ReportDeclarations, AFilterFigureReadsTheDeclaredNoisesAndMix) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const ReportLayout layout = layout_of(R"(
[[figure]]
kind = "filter_recall"
tasks = ["NeedlePick"]
noises = ["type1"]
method = "dsp"
mix = [25, 25]
caption = "{runs} runs"
[[figure]]
kind = "filter_recall"
name = "none_{task}"
tasks = ["NeedlePick"]
noises = ["gaussian"]
method = "dsp"
mix = [15, 35]
caption = "c"
)");
  std::string dir;
  const ReportFiles r = page_of("declared_filter", layout, &dir);
  EXPECT_EQ(r.figures, 1);
  const std::string dat = file_format::read_sealed(dir + "/report/figures/filter_NeedlePick.dat", "report");
  EXPECT_EQ(dat.rfind("# type1 (threshold strict): step recall accuracy, means over 3 runs\n", 0), 0u) << dat;
  EXPECT_EQ(dat.find("gaussian"), std::string::npos) << dat;
  const std::string html = read_file(r.page);
  EXPECT_NE(html.find("</b> 3 runs <a"), std::string::npos);  // {runs} filled in
  EXPECT_NE(html.find("none_NeedlePick: no online DSP runs at (15,35) with a filter log on NeedlePick"), std::string::npos);
}

TEST(ReportDeclarations, ClaimsReadTheDeclaredCells) {
  const std::string dir = testing::fresh_dir("declared_claims");
  testing::write_fake_results(dir, testing::plausible, 5);
  const auto results = read_results(dir + "/results.csv");
  // The paper's claims need the six manipulation tasks; declared on the two the run has, they decide.
  const auto paper = check_claims(testing::paper_layout().claims, results, {}, 1, 500);
  EXPECT_EQ(paper.at(3).verdict, "inconclusive: 2 of 6 tasks run");
  const ReportLayout layout = layout_of(R"(
[[claim]]
name = "beats_baseline"
method = "dsp"
versus = "bc"
mix = [100, 0]
threshold = "mean"
tasks = ["NeedleReach", "NeedlePick"]
[[claim]]
name = "saturation"
method = "dsp"
threshold = "mean"
clean = [10, 25, 50]
tasks = ["NeedleReach", "NeedlePick"]
[[claim]]
name = "online_beats_offline"
method = "dsp"
versus_mode = "offline"
threshold = "strict"
mix = [25, 25]
noises = ["type1"]
tasks = ["NeedlePick"]
)");
  const auto claims = check_claims(layout.claims, results, {}, 1, 500);
  ASSERT_EQ(claims.size(), 3u);
  EXPECT_EQ(claims[0].claim, paper.at(3).claim);  // the paper's wording whatever the cells
  EXPECT_EQ(claims[0].verdict, "reproduced") << claims[0].evidence;
  EXPECT_EQ(claims[0].evidence.find("IQM DSP 0."), 0u) << claims[0].evidence;  // DSP ≈ 0.8 vs BC ≈ 0.7 at 100
  EXPECT_NE(claims[0].evidence.find(" vs BC 0."), std::string::npos) << claims[0].evidence;
  EXPECT_NE(claims[0].evidence.find("over 2 tasks × 5 runs"), std::string::npos) << claims[0].evidence;
  EXPECT_EQ(claims[1].evidence.find("IQM(50) − IQM(25) = "), 0u) << claims[1].evidence;
  EXPECT_NE(claims[1].evidence.find("; IQM(25) − IQM(10) = "), std::string::npos) << claims[1].evidence;
  EXPECT_EQ(claims[2].verdict, "reproduced") << claims[2].evidence;  // offline scores 0.1 lower in the fixtures
  EXPECT_EQ(claims[2].evidence.find("IQM online "), 0u) << claims[2].evidence;
  // Under Gaussian noise with the type1 threshold no cell matches: the declaration, not a literal, chose the cells.
  const ReportLayout gaussian = layout_of(R"(
[[claim]]
name = "online_beats_offline"
method = "dsp"
versus_mode = "offline"
threshold = "strict"
mix = [25, 25]
noises = ["gaussian"]
tasks = ["NeedlePick"]
)");
  EXPECT_EQ(check_claims(gaussian.claims, results, {}, 1, 500).at(0).verdict, "inconclusive: 0 of 1 tasks run");
}

TEST(ReportDeclarations, AnUnknownClaimIsAnErrorWithTheNearestName) {
  ClaimSpec spec;
  spec.name = "saturaton";
  EXPECT_EQ(dspbench::testing::error_text([&] { check_claims({spec}, {}, {}, 1, 10); }),
            "unknown claim 'saturaton'; did you mean 'saturation'? (known: action_gain, trajectory_gain, consistent_gain, "
            "beats_baseline, dex_gain, online_beats_offline, saturation, filter_rises)");
}

}  // namespace
}  // namespace dspbench::report
