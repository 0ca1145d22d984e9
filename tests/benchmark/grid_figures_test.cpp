// The grid's [[figure]] declarations: what they parse to, their defaults, and the errors a bad
// one gets (file, line, key).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "core/error.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

const std::string kArtefact =
    "[[artefact]]\nname = \"a\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n  mixes = [[4, 0]]\n  methods = [\"bc\"]\n";

std::string error_of(const std::string& sections) {
  return testing::error_text([&] { parse_grid(kArtefact + sections, "bad.toml"); });
}

TEST(GridFigures, DeclarationsParseWithTheirDefaults) {
  const Grid grid = parse_grid(R"(
[sets]
two = ["NeedlePick", "GauzeRetrieve"]
[[figure]]
kind = "filter_recall"
tasks = "two"
noises = ["gaussian", "type1"]
method = "dsp"
mix = [25, 25]
caption = "over {runs} runs"
[[figure]]
kind = "curves"
[[figure]]
kind = "thresholds"
name = "bars_{task}"
tasks = ["NeedleReach"]
noises = ["type2"]
method = "dsp"
mode = "offline"
mix = [15, 35]
thresholds = ["otsu", "mean"]
caption = "c"
[[figure]]
kind = "demo_counts"
clean = [10, 100]
caption = "d"
  [[figure.series]]
  method = "bc"
  [[figure.series]]
  method = "dsp"
  label = "Ours"
[[figure]]
kind = "profiles"
)" + kArtefact,
                               "g.toml");
  const report::ReportLayout layout = report_layout(grid);
  ASSERT_EQ(layout.figures.size(), 5u);
  std::vector<std::string> kinds;
  for (const auto& f : layout.figures) kinds.push_back(f.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"filter_recall", "curves", "thresholds", "demo_counts", "profiles"}));
  const report::FigureSpec& filter = layout.figures[0];
  EXPECT_EQ(filter.name, "filter_{task}");
  EXPECT_EQ(filter.caption, "over {runs} runs");
  EXPECT_EQ(filter.tasks, (std::vector<std::string>{"NeedlePick", "GauzeRetrieve"}));
  EXPECT_EQ(filter.method, "dsp");
  EXPECT_EQ(filter.method_label, "DSP");
  EXPECT_EQ(filter.mode, "online");  // the default
  EXPECT_EQ(filter.clean, 25);
  EXPECT_EQ(filter.perturbed, 25);
  ASSERT_EQ(filter.noises.size(), 2u);
  // threshold "paper" by default: μ̂ for action-level noise, μ̂−σ̂ for trajectory-level.
  EXPECT_EQ(filter.noises[0].noise + " " + filter.noises[0].label + " " + filter.noises[0].threshold, "gaussian Gaussian mean");
  EXPECT_EQ(filter.noises[1].noise + " " + filter.noises[1].label + " " + filter.noises[1].threshold, "type1 Type 1 strict");
  EXPECT_FALSE(filter.noises[0].trajectory);
  EXPECT_TRUE(filter.noises[1].trajectory);
  const report::FigureSpec& bars = layout.figures[2];
  EXPECT_EQ(bars.name, "bars_{task}");
  EXPECT_EQ(bars.mode, "offline");
  EXPECT_EQ(bars.thresholds, (std::vector<std::string>{"otsu", "mean"}));
  EXPECT_EQ(bars.noises.at(0).label, "Type 2");
  const report::FigureSpec& demos = layout.figures[3];
  EXPECT_EQ(demos.name, "demo_counts");
  EXPECT_TRUE(demos.tasks.empty());  // every task with rows
  EXPECT_EQ(demos.clean_counts, (std::vector<int>{10, 100}));
  ASSERT_EQ(demos.series.size(), 2u);
  EXPECT_EQ(demos.series[0].method + "/" + demos.series[0].label + "/" + demos.series[0].mode + "/" + demos.series[0].threshold,
            "bc/BC//");  // no filter: neither mode nor threshold is matched
  EXPECT_EQ(demos.series[1].method + "/" + demos.series[1].label + "/" + demos.series[1].mode + "/" + demos.series[1].threshold,
            "dsp/Ours/online/mean");  // "paper" on clean data is μ̂
}

TEST(GridFigures, AGridWithoutFiguresOrClaimsDeclaresNone) {
  const report::ReportLayout layout = report_layout(parse_grid(kArtefact, "g.toml"));
  EXPECT_TRUE(layout.figures.empty());
  EXPECT_TRUE(layout.claims.empty());
}

TEST(GridFigures, ThePaperGridDeclaresThePagesFigures) {
  const report::ReportLayout layout = report_layout(load_grid("paper"));
  std::vector<std::string> kinds;
  for (const auto& f : layout.figures) kinds.push_back(f.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"filter_recall", "curves", "thresholds", "demo_counts", "profiles"}));
  EXPECT_EQ(layout.figures[0].tasks, (std::vector<std::string>{"NeedlePick", "GauzeRetrieve", "BiPegTransfer", "NeedleReach"}));
  EXPECT_EQ(layout.figures[2].thresholds,
            (std::vector<std::string>{"mean", "strict", "strict_var", "loose", "otsu", "gmm", "kmeans"}));
  EXPECT_EQ(layout.figures[3].clean_counts, (std::vector<int>{10, 25, 50, 75, 100}));
  // The other grids' pages draw the same figures.
  for (const std::string other : {"reference", "readme"}) {
    const report::ReportLayout l = report_layout(load_grid(other));
    ASSERT_EQ(l.figures.size(), layout.figures.size()) << other;
    for (size_t i = 0; i < l.figures.size(); ++i) {
      EXPECT_EQ(l.figures[i].kind, layout.figures[i].kind) << other;
      EXPECT_EQ(l.figures[i].caption, layout.figures[i].caption) << other;
      EXPECT_EQ(l.figures[i].tasks, layout.figures[i].tasks) << other;
    }
    EXPECT_EQ(l.claims.size(), layout.claims.size()) << other;
  }
}

TEST(GridFigures, BadDeclarationsAreErrorsNamingTheFileLineAndKey) {
  const std::string filter = "[[figure]]\nkind = \"filter_recall\"\ntasks = [\"NeedlePick\"]\nnoises = [\"gaussian\"]\n"
                             "method = \"dsp\"\nmix = [25, 25]\ncaption = \"c\"\n";
  EXPECT_EQ(error_of(filter), "(no error)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"treshold\"\n"),
            "bad.toml:8: unknown figure kind 'treshold'; did you mean 'thresholds'? (known: curves, demo_counts, "
            "filter_recall, profiles, thresholds)");
  EXPECT_EQ(error_of("[[figure]]\ncaption = \"c\"\n"), "bad.toml:7: a [[figure]] needs 'kind'");
  EXPECT_EQ(error_of(filter + "thresholds = [\"mean\"]\n"),
            "bad.toml:14: unknown filter_recall figure key 'thresholds' (known: caption, kind, method, mix, mode, name, "
            "noises, tasks, threshold)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"curves\"\ntasks = [\"NeedlePick\"]\n"),
            "bad.toml:9: unknown curves figure key 'tasks' (known: kind)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"thresholds\"\ntasks = [\"NeedlePick\"]\nnoises = [\"gaussian\"]\nmethod = \"dsp\"\n"
                     "mix = [25, 25]\ncaption = \"c\"\n"),
            "bad.toml:7: a thresholds figure needs 'thresholds'");
  EXPECT_EQ(error_of(filter + "threshold = { type1 = \"strict\" }\n"), "bad.toml:14: 'threshold' needs a 'default' threshold");
  EXPECT_EQ(error_of(filter + "threshold = { default = \"mean\", typ1 = \"strict\" }\n"),
            "bad.toml:14: threshold: unknown noise 'typ1'; did you mean 'type1'? (known: default, gaussian, uniform, poisson, "
            "type1, type2, type3)");
  EXPECT_EQ(error_of(filter + "mode = \"onlin\"\n"),
            "bad.toml:14: unknown mode 'onlin'; did you mean 'online'? (known: online, offline)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"filter_recall\"\ntasks = [\"NeedlePick\"]\nnoises = [\"gausian\"]\nmethod = \"dsp\"\n"
                     "mix = [25, 25]\ncaption = \"c\"\n"),
            "bad.toml:10: unknown noise 'gausian'; did you mean 'gaussian'? (known: gaussian, uniform, poisson, type1, type2, "
            "type3)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"filter_recall\"\ntasks = [\"NeedlePick\"]\nnoises = [\"gaussian\"]\nmethod = \"bc\"\n"
                     "mix = [25, 25]\ncaption = \"c\"\n"),
            "bad.toml:11: a filter_recall figure needs a method with a filter; 'bc' has none");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"filter_recall\"\ntasks = [\"NeedlePick\"]\nnoises = [\"gaussian\"]\nmethod = \"dsp\"\n"
                     "mix = [25]\ncaption = \"c\"\n"),
            "bad.toml:12: 'mix' must be [N, Ñ] (two integers)");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"filter_recall\"\ntasks = [\"NeedlePick\", \"NeedleReach\"]\nnoises = [\"gaussian\"]\n"
                     "method = \"dsp\"\nmix = [25, 25]\ncaption = \"c\"\nname = \"one\"\n"),
            "bad.toml:14: figure name 'one' needs {task}: the figure is drawn per task");
  EXPECT_EQ(error_of(filter + filter), "bad.toml:14: figure 'filter_NeedlePick' is declared twice");
  EXPECT_EQ(error_of(filter + "name = \"a/{task}\"\n"),
            "bad.toml:14: figure name 'a/{task}' must be 1-64 letters, digits, '_' or '-' (and {task}): it names files");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"demo_counts\"\nclean = [10]\ncaption = \"c\"\n  [[figure.series]]\n"
                     "  method = \"bc\"\n  mode = \"online\"\n"),
            "bad.toml:13: 'mode' applies to a method with a filter; 'bc' has none");
  EXPECT_EQ(error_of("[[figure]]\nkind = \"demo_counts\"\nclean = [0]\ncaption = \"c\"\n  [[figure.series]]\n  method = \"bc\"\n"),
            "bad.toml:9: 'clean' must list episode counts in [1, 1000000]");
}

}  // namespace
}  // namespace dspbench

namespace dspbench {
namespace {

// page_from: a grid of a subset of the paper's cells takes the paper grid's page declarations.
TEST(GridPageFrom, TakesTheNamedGridsFiguresAndClaims) {
  const Grid paper = load_grid("paper");
  const Grid g = parse_grid("page_from = \"paper\"\n" + kArtefact, "g.toml");
  EXPECT_EQ(g.page_from, "paper");
  ASSERT_EQ(g.figures.size(), paper.figures.size());
  ASSERT_EQ(g.claims.size(), paper.claims.size());
  ASSERT_FALSE(g.figures.empty());
  EXPECT_EQ(g.figures.front().kind, paper.figures.front().kind);
  EXPECT_EQ(g.claims.back().name, paper.claims.back().name);
  // The shipped grids that run subsets of the paper's cells use it.
  for (const std::string name : {"reference", "readme"}) EXPECT_EQ(load_grid(name).claims.size(), paper.claims.size()) << name;
}

TEST(GridPageFrom, ErrorsNameTheFileLineAndGrid) {
  EXPECT_EQ(testing::error_text([] { parse_grid("page_from = \"papr\"\n" + kArtefact, "bad.toml"); }).rfind(
                "bad.toml:1: page_from: unknown grid 'papr'; did you mean 'paper'?", 0),
            0u)
      << testing::error_text([] { parse_grid("page_from = \"papr\"\n" + kArtefact, "bad.toml"); });
  EXPECT_EQ(testing::error_text([] { parse_grid("page_from = 3\n" + kArtefact, "bad.toml"); }),
            "bad.toml:1: 'page_from' must be a string, got an integer");
  EXPECT_EQ(testing::error_text([] { parse_grid("page_from = \"paper\"\n" + kArtefact + "[[figure]]\nkind = \"curves\"\n", "bad.toml"); }),
            "bad.toml:1: 'page_from' takes the figures and claims of grid 'paper'; this grid declares its own too (keep one of the two)");
}

}  // namespace
}  // namespace dspbench
