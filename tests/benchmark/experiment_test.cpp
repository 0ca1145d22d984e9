// Experiment files (benchmark/experiment.hpp) and `dspbench run`, which runs one and seals it into
// its results directory for `page` and `report`.
#include "benchmark/experiment.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/benchmark/results_text.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;
using testing::error_text;

CommandResult run(const std::string& args) { return test_support::run_dspbench(args); }
std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_experiment_" + name); }
std::string tiny_grid() { return std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml"; }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Experiment, ParsesEveryKeyAndReadsBackItsOwnText) {
  const Experiment e = parse_experiment(R"(# a comment
name = "mine"
description = "BC and DSP, \"quoted\" and 'single'"
grid = "grids/readme.toml"
profile = "smoke"
results = "results/mine"
only = ["a", "b"]
jobs = 3
no_paper = true
)",
                                        "mine.toml");
  EXPECT_EQ(e.name, "mine");
  EXPECT_EQ(e.description, "BC and DSP, \"quoted\" and 'single'");
  EXPECT_EQ(e.grid, "grids/readme.toml");
  EXPECT_EQ(e.profile, "smoke");
  EXPECT_EQ(e.results, "results/mine");
  EXPECT_EQ(e.only, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(e.jobs, 3);
  EXPECT_TRUE(e.no_paper);
  EXPECT_EQ(e.grid_line, 4);
  EXPECT_EQ(e.profile_line, 5);
  const Experiment back = parse_experiment(experiment_text(e), "back.toml");
  EXPECT_EQ(back.name, e.name);
  EXPECT_EQ(back.description, e.description);
  EXPECT_EQ(back.grid, e.grid);
  EXPECT_EQ(back.profile, e.profile);
  EXPECT_EQ(back.results, e.results);
  EXPECT_EQ(back.only, e.only);
  EXPECT_EQ(back.jobs, e.jobs);
  EXPECT_EQ(back.no_paper, e.no_paper);
  EXPECT_TRUE(same_cells(back, e));
  EXPECT_EQ(experiment_text(back), experiment_text(e));
}

TEST(Experiment, DefaultsNameFromTheFileAndOptionalKeys) {
  const Experiment e = parse_experiment("grid = \"paper\"\nprofile = \"quick\"\nresults = \"r\"\nonly = \"baselines\"\n",
                                        "dir/short.toml");
  EXPECT_EQ(e.name, "short");
  EXPECT_EQ(e.only, std::vector<std::string>{"baselines"});
  EXPECT_EQ(e.jobs, 2);
  EXPECT_FALSE(e.no_paper);
  EXPECT_TRUE(e.description.empty());
}

TEST(Experiment, RefusesUnknownKeysWrongTypesAndMissingKeysNamingFileAndLine) {
  const std::string base = "grid = \"paper\"\nprofile = \"quick\"\nresults = \"r\"\n";
  EXPECT_EQ(error_text([&] { parse_experiment(base + "resuts = \"x\"\n", "e.toml"); }),
            "e.toml:4: unknown experiment key 'resuts' (known: name, description, grid, profile, results, only, jobs, "
            "no_paper)");
  EXPECT_EQ(error_text([&] { parse_experiment(base + "jobs = \"2\"\n", "e.toml"); }),
            "e.toml:4: 'jobs' must be an integer, got a string");
  EXPECT_EQ(error_text([&] { parse_experiment(base + "jobs = 0\n", "e.toml"); }),
            "e.toml:4: 'jobs' must be an integer in [1, 256], got 0");
  EXPECT_EQ(error_text([&] { parse_experiment(base + "no_paper = 1\n", "e.toml"); }),
            "e.toml:4: 'no_paper' must be true or false, got an integer");
  EXPECT_EQ(error_text([&] { parse_experiment("grid = 3\nprofile = \"quick\"\nresults = \"r\"\n", "e.toml"); }),
            "e.toml:1: 'grid' must be a string, got an integer");
  EXPECT_EQ(error_text([&] { parse_experiment(base + "only = [1]\n", "e.toml"); }), "e.toml:4: 'only' must list strings");
  EXPECT_EQ(error_text([&] { parse_experiment("profile = \"quick\"\nresults = \"r\"\n", "e.toml"); }),
            "e.toml: no 'grid' (an experiment names its grid, profile and results directory)");
  EXPECT_EQ(error_text([&] { parse_experiment("grid = \"\"\nprofile = \"quick\"\nresults = \"r\"\n", "e.toml"); }),
            "e.toml:1: 'grid' must not be empty");
  EXPECT_TRUE(contains(error_text([&] { parse_experiment("grid = [\n", "e.toml"); }), "e.toml:")) << "a TOML syntax error";
}

TEST(Experiment, AGridOrProfileThatIsNotThereIsNamedAtItsLine) {
  const Experiment no_grid = parse_experiment("description = \"d\"\ngrid = \"nogrid\"\nprofile = \"smoke\"\nresults = \"r\"\n", "e.toml");
  const std::string grid_error = error_text([&] { check_experiment(no_grid); });
  EXPECT_EQ(grid_error.rfind("e.toml:2: grid 'nogrid': unknown grid 'nogrid'", 0), 0u) << grid_error;
  const Experiment no_profile = parse_experiment("grid = \"paper\"\nprofile = \"smok\"\nresults = \"r\"\n", "e.toml");
  const std::string profile_error = error_text([&] { check_experiment(no_profile); });
  EXPECT_EQ(profile_error.rfind("e.toml:2: profile 'smok': unknown profile 'smok'; did you mean 'smoke'?", 0), 0u)
      << profile_error;
  const Experiment no_artefact = parse_experiment("grid = \"readme\"\nprofile = \"smoke\"\nresults = \"r\"\nonly = \"x\"\n", "e.toml");
  const std::string only_error = error_text([&] { check_experiment(no_artefact); });
  EXPECT_EQ(only_error.rfind("e.toml:4: only 'x': unknown artefact 'x' (known: needle_pick)", 0), 0u) << only_error;
  EXPECT_EQ(error_text([&] { load_experiment("nope"); }).rfind("unknown experiment 'nope'", 0), 0u);
}

// Every experiment the repository ships parses, names a grid, profile and artefacts that exist, and
// says what it is; and the build's data directory finds each by name.
TEST(Experiment, EveryShippedExperimentParsesAndNamesWhatExists) {
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(DSPBENCH_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".toml") continue;
    ++seen;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    const Experiment e = parse_experiment(read_file(path), path);
    EXPECT_EQ(e.name, entry.path().stem().string());
    EXPECT_FALSE(e.description.empty());
    EXPECT_EQ(error_text([&] { check_experiment(e); }), "(no error)");
    EXPECT_EQ(load_experiment(e.name).grid, e.grid);
  }
  EXPECT_GE(seen, 8);
  for (const char* name : {"readme", "reference", "reference_recorded", "reference_bipsm", "reference_schedule",
                           "reference_schedule_recorded", "reference_bipsm_long", "reference_reading_no_jaw_recorded"})
    EXPECT_EQ(error_text([&] { load_experiment(name); }), "(no error)") << name;
}

// docs/guide/sweeps.md shows experiments/readme.toml as it is.
TEST(Experiment, TheGuidesExampleIsTheShippedReadmeExperiment) {
  const std::string guide = read_file(std::string(DSPBENCH_SOURCE_DIR) + "/docs/guide/sweeps.md");
  const std::string open = "```toml\n";
  const size_t at = guide.find(open);
  ASSERT_NE(at, std::string::npos);
  const size_t end = guide.find("```", at + open.size());
  ASSERT_NE(end, std::string::npos);
  const std::string block = guide.substr(at + open.size(), end - at - open.size());
  EXPECT_EQ(block, read_file(std::string(DSPBENCH_SOURCE_DIR) + "/experiments/readme.toml"));
  const Experiment e = parse_experiment(block, "docs/guide/sweeps.md");
  EXPECT_EQ(e.grid, "readme");
  EXPECT_EQ(e.profile, "readme");
  EXPECT_EQ(e.results, "results/readme");
}

// An experiment file of the tiny grid on the smoke profile (seconds).
std::string write_tiny_experiment(const std::string& dir, const std::string& name, const std::string& only,
                                  const std::string& results) {
  const std::string path = dir + "/" + name + ".toml";
  write_file_atomically(path, "description = \"tiny\"\ngrid = \"" + tiny_grid() + "\"\nprofile = \"smoke\"\nresults = \"" +
                                  results + "\"\nonly = \"" + only + "\"\n");
  return path;
}

TEST(ExperimentCli, RunSealsTheExperimentAndWritesWhatTheSameSweepWrites) {
  const std::string dir = temp_dir("run");
  const std::string results = dir + "/results", swept = dir + "/swept";
  const std::string file = write_tiny_experiment(dir, "tiny_small", "small", results);
  const CommandResult ran = run("run " + file + " --jobs 2");
  ASSERT_EQ(ran.exit_code, 0) << ran.out;
  EXPECT_TRUE(contains(ran.out, "experiment: " + results + "/experiment.toml")) << ran.out;
  EXPECT_TRUE(contains(ran.out, "table: " + results + "/tables/small.tex")) << ran.out;
  // Sealed: a header line with its checksum, read back as the experiment that ran.
  const std::string sealed_text = read_file(results + "/experiment.toml");
  EXPECT_EQ(sealed_text.rfind("# dspbench experiment v1 fnv1a64=", 0), 0u) << sealed_text;
  const Experiment sealed = read_sealed_experiment(results);
  EXPECT_EQ(sealed.name, "tiny_small");
  EXPECT_EQ(sealed.grid, tiny_grid());
  EXPECT_EQ(sealed.profile, "smoke");
  EXPECT_EQ(sealed.results, results);
  EXPECT_EQ(sealed.only, std::vector<std::string>{"small"});

  const CommandResult sweep = run("sweep --grid " + tiny_grid() + " --profile smoke --only small --results " + swept + " --jobs 2");
  ASSERT_EQ(sweep.exit_code, 0) << sweep.out;
  EXPECT_FALSE(file_exists(swept + "/experiment.toml"));
  EXPECT_EQ(test_support::results_without_wall_time(results), test_support::results_without_wall_time(swept));
  for (const char* table : {"/tables/small.csv", "/tables/small.tex", "/artefacts/small.csv"})
    EXPECT_EQ(read_file(results + table), read_file(swept + table)) << table;

  // Again: every cell cached, the sealed file as it was.
  const CommandResult again = run("run " + file);
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_TRUE(contains(again.out, "4 cells: 4 cached, 0 computed, 0 failed")) << again.out;
  EXPECT_EQ(read_file(results + "/experiment.toml"), sealed_text);

  // --results overrides the file's directory, and the seal says so.
  const CommandResult elsewhere = run("run " + file + " --results " + dir + "/other --dry-run");
  ASSERT_EQ(elsewhere.exit_code, 0) << elsewhere.out;
  EXPECT_TRUE(contains(elsewhere.out, "results " + dir + "/other")) << elsewhere.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/other/experiment.toml")) << "--dry-run seals nothing";
}

TEST(ExperimentCli, ARunIntoADirectoryOfAnotherExperimentIsRefusedNamingBoth) {
  const std::string dir = temp_dir("refuse");
  const std::string results = dir + "/results";
  const std::string first = write_tiny_experiment(dir, "first", "small", results);
  const std::string second = write_tiny_experiment(dir, "second", "curves", results);
  ASSERT_EQ(run("run " + first).exit_code, 0);
  const std::string before = read_file(results + "/results.csv");
  const CommandResult refused = run("run " + second);
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_TRUE(contains(refused.out, "results directory '" + results + "' holds experiment 'first' (grid " + tiny_grid() +
                                        ", profile smoke, only small) (" + results + "/experiment.toml), not experiment "
                                        "'second' (grid " + tiny_grid() + ", profile smoke, only curves) from " + second))
      << refused.out;
  EXPECT_FALSE(contains(refused.out, "computed")) << "no cell ran";
  EXPECT_EQ(read_file(results + "/results.csv"), before);
  EXPECT_EQ(read_sealed_experiment(results).name, "first");
}

TEST(ExperimentCli, PageAndReportTakeGridAndProfileFromTheSealedExperimentUnlessAFlagSays) {
  const std::string dir = temp_dir("page");
  const std::string results = dir + "/results";
  ASSERT_EQ(run("run " + write_tiny_experiment(dir, "tiny_small", "small", results)).exit_code, 0);
  const std::string caption = "three clean and three perturbed NeedleReach episodes. Profile ";
  // No flag: the tiny grid's table, captioned with the sealed profile.
  const CommandResult page = run("page --results " + results);
  ASSERT_EQ(page.exit_code, 0) << page.out;
  EXPECT_TRUE(contains(read_file(results + "/report/report.html"), caption + "smoke;"));
  // A flag wins.
  const CommandResult flagged = run("page --results " + results + " --profile quick");
  ASSERT_EQ(flagged.exit_code, 0) << flagged.out;
  EXPECT_TRUE(contains(read_file(results + "/report/report.html"), caption + "quick;"));
  // report: the tiny grid's artefacts with the smoke profile (quick's 3 seeds would leave `small` short).
  const CommandResult report = run("report --results " + results + " --only small");
  EXPECT_EQ(report.exit_code, 0) << report.out;
  EXPECT_TRUE(contains(report.out, results + "/artefacts/small.csv")) << report.out;
  const CommandResult report_quick = run("report --results " + results + " --only small --profile quick");
  EXPECT_EQ(report_quick.exit_code, 3) << report_quick.out;
  EXPECT_TRUE(contains(report_quick.out, "fewer finished seeds than the profile's 3")) << report_quick.out;
  // Without the experiment file, today's defaults: the paper grid has no artefact 'small'.
  std::filesystem::remove(results + "/experiment.toml");
  const CommandResult plain = run("report --results " + results + " --only small");
  EXPECT_EQ(plain.exit_code, 2) << plain.out;
  EXPECT_TRUE(contains(plain.out, "unknown artefact 'small'")) << plain.out;
}

}  // namespace
}  // namespace dspbench
