// The grid's [[claim]] declarations: which cells each claim reads, their defaults, and the errors
// a bad one gets (file, line, key; an unknown claim suggests the nearest name).
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "core/error.hpp"
#include "report/claims.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

const std::string kArtefact =
    "[[artefact]]\nname = \"a\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n  mixes = [[4, 0]]\n  methods = [\"bc\"]\n";

std::string error_of(const std::string& sections) {
  return testing::error_text([&] { parse_grid(kArtefact + sections, "bad.toml"); });
}

TEST(GridClaims, DeclarationsParseWithTheirDefaults) {
  const Grid grid = parse_grid(R"(
[sets]
pair = ["NeedleReach", "NeedlePick"]
[[claim]]
name = "trajectory_gain"
method = "dsp"
versus = "dp"
mix = [15, 35]
tasks = "pair"
noises = ["type2", "type3"]
[[claim]]
name = "dex_gain"
method = "dsp"
mode = "offline"
threshold = "otsu"
mix = [100, 0]
tasks = ["BiPegTransfer"]
paper = "baselines|{task}|DEX"
[[claim]]
name = "saturation"
method = "dsp"
threshold = { default = "gmm", type1 = "strict" }
clean = [10, 50, 100]
tasks = ["NeedlePick"]
)" + kArtefact,
                               "g.toml");
  const report::ReportLayout layout = report_layout(grid);
  ASSERT_EQ(layout.claims.size(), 3u);
  const report::ClaimSpec& gain = layout.claims[0];
  EXPECT_EQ(gain.name, "trajectory_gain");
  EXPECT_EQ(gain.method + "/" + gain.method_label + " " + gain.versus + "/" + gain.versus_label, "dsp/DSP dp/Perturbed");
  EXPECT_EQ(gain.mode, "online");  // the default
  // threshold "paper" by default: μ̂, and μ̂−σ̂ for the trajectory-level types.
  EXPECT_EQ(gain.threshold.of("gaussian") + " " + gain.threshold.of("type2") + " " + gain.threshold.of("none"), "mean strict mean");
  EXPECT_EQ(gain.clean, 15);
  EXPECT_EQ(gain.perturbed, 35);
  EXPECT_EQ(gain.tasks, (std::vector<std::string>{"NeedleReach", "NeedlePick"}));
  // NeedleReach defines no Type 3 perturbation: the claim expects no such cell.
  EXPECT_EQ(gain.undefined, (std::set<std::string>{"NeedleReach/type3"}));
  const report::ClaimSpec& dex = layout.claims[1];
  EXPECT_EQ(dex.mode, "offline");
  EXPECT_EQ(dex.threshold.of("none"), "otsu");
  EXPECT_EQ(dex.paper, "baselines|BiPegTransfer|DEX");
  const report::ClaimSpec& saturation = layout.claims[2];
  EXPECT_EQ(saturation.clean_counts, (std::vector<int>{10, 50, 100}));
  EXPECT_EQ(saturation.threshold.of("type1") + " " + saturation.threshold.of("none"), "strict gmm");
}

TEST(GridClaims, ThePaperGridDeclaresEveryRegisteredClaimInThePapersOrder) {
  const report::ReportLayout layout = report_layout(load_grid("paper"));
  std::vector<std::string> names;
  for (const auto& c : layout.claims) names.push_back(c.name);
  EXPECT_EQ(names, report::claim_registry().names());
  const std::vector<std::string> psm = {"NeedleReach", "GauzeRetrieve", "NeedlePick", "PegTransfer", "NeedleRegrasp", "BiPegTransfer"};
  EXPECT_EQ(layout.claims[0].tasks, psm);
  EXPECT_EQ(layout.claims[1].undefined, (std::set<std::string>{"NeedleReach/type3"}));
  EXPECT_EQ(layout.claims[5].versus_mode, "offline");
  EXPECT_EQ(layout.claims[6].clean_counts, (std::vector<int>{10, 75, 100}));
  EXPECT_EQ(layout.claims[7].tasks, (std::vector<std::string>{"NeedlePick", "GauzeRetrieve", "BiPegTransfer"}));
}

TEST(GridClaims, BadDeclarationsAreErrorsNamingTheFileLineAndKey) {
  const std::string dex = "[[claim]]\nname = \"dex_gain\"\nmethod = \"dsp\"\nmix = [100, 0]\ntasks = [\"BiPegTransfer\"]\n"
                          "paper = \"baselines|{task}|DEX\"\n";
  EXPECT_EQ(error_of(dex), "(no error)");
  EXPECT_EQ(error_of("[[claim]]\nname = \"action_gian\"\n"),
            "bad.toml:8: unknown claim 'action_gian'; did you mean 'action_gain'? (known: action_gain, trajectory_gain, "
            "consistent_gain, beats_baseline, dex_gain, online_beats_offline, saturation, filter_rises)");
  EXPECT_EQ(error_of("[[claim]]\nmethod = \"dsp\"\n"), "bad.toml:7: a [[claim]] needs 'name'");
  EXPECT_EQ(error_of(dex + "versus = \"bc\"\n"),
            "bad.toml:13: unknown claim 'dex_gain' key 'versus' (known: method, mix, mode, name, paper, tasks, threshold)");
  EXPECT_EQ(error_of("[[claim]]\nname = \"dex_gain\"\nmethod = \"dsp\"\nmix = [100, 0]\ntasks = [\"BiPegTransfer\"]\n"),
            "bad.toml:7: claim 'dex_gain' needs 'paper'");
  EXPECT_EQ(error_of("[[claim]]\nname = \"dex_gain\"\nmethod = \"dsp\"\nmix = [100, 0]\ntasks = [\"BiPegTransfer\", \"NeedlePick\"]\n"
                     "paper = \"baselines|{task}|DEX\"\n"),
            "bad.toml:11: claim 'dex_gain' needs exactly 1 in 'tasks', got 2");
  EXPECT_EQ(error_of("[[claim]]\nname = \"dex_gain\"\nmethod = \"bc\"\nmix = [100, 0]\ntasks = [\"BiPegTransfer\"]\n"
                     "paper = \"baselines|{task}|DEX\"\n"),
            "bad.toml:9: claim 'dex_gain' is about a method with a filter; 'bc' has none");
  EXPECT_EQ(error_of("[[claim]]\nname = \"dex_gain\"\nmethod = \"dsp\"\nmix = [100, 0]\ntasks = [\"BiPegTransfer\"]\n"
                     "paper = \"baselines|DEX\"\n"),
            "bad.toml:12: 'paper' must be \"table|row|column\" (with {task}), got 'baselines|DEX'");
  EXPECT_EQ(error_of("[[claim]]\nname = \"beats_baseline\"\nmethod = \"dsp\"\nversus = \"dsp\"\nmix = [100, 0]\n"
                     "tasks = [\"NeedlePick\"]\n"),
            "bad.toml:10: claim 'beats_baseline' compares with a method without a filter (matched by method and mix only); "
            "'dsp' has one");
  EXPECT_EQ(error_of("[[claim]]\nname = \"online_beats_offline\"\nmethod = \"dsp\"\nversus_mode = \"online\"\nmix = [25, 25]\n"
                     "tasks = [\"NeedlePick\"]\nnoises = [\"gaussian\"]\n"),
            "bad.toml:10: claim 'online_beats_offline' compares mode 'online' with itself");
  EXPECT_EQ(error_of("[[claim]]\nname = \"saturation\"\nmethod = \"dsp\"\nclean = [75, 10, 100]\ntasks = [\"NeedlePick\"]\n"),
            "bad.toml:10: 'clean' must list distinct counts in ascending order");
  EXPECT_EQ(error_of("[[claim]]\nname = \"saturation\"\nmethod = \"dsp\"\nclean = [10, 100]\ntasks = [\"NeedlePick\"]\n"),
            "bad.toml:10: claim 'saturation' needs exactly 3 in 'clean', got 2");
  EXPECT_EQ(error_of(dex + dex), "bad.toml:13: claim 'dex_gain' is declared twice");
}

}  // namespace
}  // namespace dspbench
