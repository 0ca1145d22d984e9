// The dspbench executable, exercised as a user runs it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "tests/benchmark/command.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;

CommandResult run(const std::string& args) { return test_support::run_dspbench(args); }
std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_cli_" + name); }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      cells.push_back(cell);
      cell.clear();
    } else cell += c;
  }
  cells.push_back(cell);
  return cells;
}

// Header and the single row of a result file, with wall_seconds blanked.
std::pair<std::string, std::string> row_without_wall_time(const std::string& path) {
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  const auto names = split(header);
  auto values = split(row);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == "wall_seconds") values[i] = "";
  std::string joined;
  for (const auto& v : values) joined += v + "|";
  return {header, joined};
}

std::string train_command(int seed) {
  return "train --task NeedleReach --method dsp --clean 4 --perturbed 4 --noise gaussian --profile smoke --seed " +
         std::to_string(seed);
}
const std::string kTrain = train_command(7);

TEST(Cli, TrainWritesOneRowWithTheDocumentedColumnsFirst) {
  const std::string dir = temp_dir("train");
  const CommandResult r = run(std::string(kTrain) + " --out " + dir + "/a.csv");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto [header, row] = row_without_wall_time(dir + "/a.csv");
  EXPECT_EQ(header.rfind("task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,", 0), 0u) << header;
  for (const char* column : {"config_hash", "git_commit", "source_digest", "compiler", "cxx_flags", "bullet_version",
                             "eigen_version", "profile", "wall_seconds", "filter_recall", "method_options"})
    EXPECT_NE(header.find(column), std::string::npos) << column;
  EXPECT_EQ(row.rfind("NeedleReach|dsp|4|4|gaussian|mean|online|7|", 0), 0u) << row;
  EXPECT_TRUE(file_exists(dir + "/a.csv.filter.csv"));
}

TEST(Cli, SameCommandTwiceAndAcrossThreadCountsGivesTheSameRow) {
  const std::string dir = temp_dir("determinism");
  ASSERT_EQ(run(std::string(kTrain) + " --threads 1 --out " + dir + "/a.csv").exit_code, 0);
  ASSERT_EQ(run(std::string(kTrain) + " --threads 1 --out " + dir + "/b.csv").exit_code, 0);
  ASSERT_EQ(run(std::string(kTrain) + " --threads 2 --out " + dir + "/c.csv").exit_code, 0);
  EXPECT_EQ(row_without_wall_time(dir + "/a.csv"), row_without_wall_time(dir + "/b.csv"));
  EXPECT_EQ(row_without_wall_time(dir + "/a.csv"), row_without_wall_time(dir + "/c.csv"));
  EXPECT_EQ(read_file(dir + "/a.csv.filter.csv"), read_file(dir + "/c.csv.filter.csv"));
  // A different seed is a different cell.
  ASSERT_EQ(run(train_command(8) + " --out " + dir + "/d.csv").exit_code, 0);
  EXPECT_NE(row_without_wall_time(dir + "/a.csv"), row_without_wall_time(dir + "/d.csv"));
}

// Offline mode scores the set once: one filter row at step 0, over D̃ by default (and D too in
// the clean-too reading, --filter-clean true); the log's last column counts the D samples scored.
TEST(Cli, OfflineModeLogsOnePassOverTheScoredSet) {
  const std::string dir = temp_dir("offline");
  const std::string base = "train --task NeedleReach --method dsp --clean 2 --perturbed 3 --noise uniform --profile smoke "
                           "--seed 5 --mode offline --threshold kmeans";
  ASSERT_EQ(run(base + " --filter-clean true --out " + dir + "/all.csv").exit_code, 0);
  ASSERT_EQ(run(base + " --out " + dir + "/noisy.csv").exit_code, 0);
  auto pass_of = [&](const std::string& file) {
    std::istringstream in(file_format::read_sealed(dir + "/" + file + ".filter.csv", "filter_log"));
    std::string header, row, extra;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_FALSE(std::getline(in, extra)) << file << " has more than one pass";
    return split(row);
  };
  const auto all = pass_of("all.csv");
  const auto noisy = pass_of("noisy.csv");
  EXPECT_EQ(all[0], "0");
  EXPECT_EQ(all[1], "250");    // seen: (2 + 3) episodes × 50 steps
  EXPECT_EQ(noisy[1], "150");  // only D̃ is scored
  EXPECT_EQ(all[2], noisy[2]);  // the same perturbed transitions
  EXPECT_EQ(all.back(), "100");  // clean_set_scored: D's 2 × 50 transitions
  EXPECT_EQ(noisy.back(), "0");  // the default scores no clean sample
  const auto [header, row] = row_without_wall_time(dir + "/all.csv");
  EXPECT_NE(row.find("|kmeans|offline|5|"), std::string::npos) << row;
}

TEST(Cli, BadInputIsNamedAndWritesNothing) {
  const std::string dir = temp_dir("bad");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"train --task NeedleReach --method dps --clean 4 --seed 1 --profile smoke",
       "unknown method 'dps'; did you mean 'dp'?"},
      {"train --task NeedleRaech --method bc --clean 4 --seed 1 --profile smoke",
       "unknown task 'NeedleRaech'; did you mean 'NeedleReach'?"},
      {"train --task NeedleReach --method bc --clean 4 --perturbed 4 --noise gauss --seed 1 --profile smoke",
       "unknown noise 'gauss'"},
      {"train --task NeedleReach --method dsp --clean 4 --perturbed 4 --noise gaussian --threshold otsuu --seed 1 --profile smoke",
       "unknown threshold 'otsuu'; did you mean 'otsu'?"},
      {"train --task NeedleReach --method dsp --clean 4 --mode sometimes --seed 1 --profile smoke",
       "unknown mode 'sometimes' (known: online, offline)"},
      {"train --task NeedleReach --method bc --clean -3 --seed 1 --profile smoke", "--clean must not be negative, got -3"},
      {"train --task NeedleReach --method bc --clean 4 --perturbed 2 --seed 1 --profile smoke", "needs --noise"},
      {"train --task NeedleReach --method bc --clean 4 --seed 1 --profile quik", "unknown profile 'quik'; did you mean 'quick'?"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(c.args + " --out " + dir + "/x.csv");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(file_exists(dir + "/x.csv"));
  const CommandResult missing = run("train --task NeedleReach");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.out.find("--method is required"), std::string::npos) << missing.out;
}

// `dspbench ab`: per setting, the exact permutation test of A above B; bad requests are named.
TEST(Cli, AbTestsOneMethodAgainstAnotherPerSetting) {
  const std::string reference = std::string(DSPBENCH_SOURCE_DIR) + "/reference";
  CommandResult r = run("ab --a " + reference + "/bipsm_long --a-method dsp --b " + reference + "/bipsm_long --b-method dp");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("BiPegTransfer (25,25) gaussian | 3 | 0.71 [0.58, 0.90] | 3 | 0.57 [0.48, 0.62] | +0.13 | 0.200 | 0.050 | not shown"),
            std::string::npos) << r.out;
  r = run("ab --a " + reference + " --a-method dsp --b " + reference + " --b-method dp --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto json = nlohmann::json::parse(r.out.substr(r.out.find('[')));
  ASSERT_EQ(json.size(), 2u);  // NeedlePick and PegTransfer at Gaussian (25,25)
  EXPECT_EQ(json[0]["a_runs"], 3);
  r = run("ab --a " + reference + " --a-method dsq --b " + reference + " --b-method dp");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--a: '" + reference + "/results.csv' has no rows of method 'dsq'"), std::string::npos) << r.out;
  // Runs of two configurations are not pooled into one side (here 20k against 40k steps).
  r = run("ab --a " + reference + " --a " + reference + "/bipsm_long --a-method dsp --b " + reference + " --b-method dp");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--a: '" + reference + "/bipsm_long' trained dsp with profile."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("only runs of one configuration are pooled"), std::string::npos) << r.out;
  r = run("ab --a " + reference + " --a-method bc --b " + reference + "/bipsm_long --b-method dp");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("no setting (task, N, N~, noise) has runs of both bc in"), std::string::npos) << r.out;
}

TEST(Cli, ExpertJsonHasTheDocumentedFields) {
  const CommandResult r = run("expert --task NeedleReach --episodes 5 --seed 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["task"], "NeedleReach");
  EXPECT_EQ(j["episodes"], 5);
  EXPECT_EQ(j["perturb"], "none");
  EXPECT_GE(j["success_rate"].get<double>(), 0.8);
}

// train --help names the methods, noises and thresholds the registries hold (it said "bc, dp or
// dsp" when six methods were registered): the list is the first column of `dspbench methods`.
TEST(Cli, TrainHelpNamesEveryRegisteredMethod) {
  const CommandResult methods = run("methods");
  ASSERT_EQ(methods.exit_code, 0) << methods.out;
  std::vector<std::string> names;
  std::istringstream lines(methods.out);
  std::string line;
  std::getline(lines, line);  // the header
  while (std::getline(lines, line))
    if (!line.empty()) names.push_back(line.substr(0, line.find(' ')));
  ASSERT_GE(names.size(), 6u) << methods.out;
  std::string listed;
  for (size_t i = 0; i < names.size(); ++i) listed += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  EXPECT_EQ(listed.rfind("bc, dp, dsp, clean_only, oracle", 0), 0u) << listed;  // and any registered since
  const CommandResult help = run("train --help");
  ASSERT_EQ(help.exit_code, 0) << help.out;
  EXPECT_NE(help.out.find("--method TEXT REQUIRED      " + listed + " (`dspbench methods` lists"), std::string::npos)
      << help.out;
  EXPECT_NE(help.out.find("--noise TEXT=none           gaussian, uniform, poisson, type1, type2 or type3\n"),
            std::string::npos) << help.out;
  EXPECT_NE(help.out.find("DSP threshold (mean, strict, strict_var, loose, otsu, gmm or kmeans)"), std::string::npos)
      << help.out;
}

TEST(Cli, TasksListsNeedleReach) {
  const CommandResult r = run("tasks");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("NeedleReach"), std::string::npos);
  EXPECT_NE(r.out.find("PSM"), std::string::npos);
}

TEST(Cli, ThresholdReadsAnErrorListAndNamesBadLines) {
  const std::string dir = temp_dir("threshold");
  write_file_atomically(dir + "/e.txt", "1\n2\n3\n6\n");
  const CommandResult ok = run("threshold --method mean --errors " + dir + "/e.txt --json");
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["method"], "mean");
  EXPECT_DOUBLE_EQ(j["threshold"].get<double>(), 3.0);
  EXPECT_EQ(j["n"], 4);
  write_file_atomically(dir + "/bad.txt", "1\n2\nabc\n");
  const CommandResult bad = run("threshold --method mean --errors " + dir + "/bad.txt");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("bad.txt:3: 'abc' is not a finite number"), std::string::npos) << bad.out;
  write_file_atomically(dir + "/zero.txt", "1\n0\n");
  const CommandResult zero = run("threshold --method otsu --errors " + dir + "/zero.txt");
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.out.find("zero.txt:2"), std::string::npos) << zero.out;
}

TEST(Cli, SweepCachesFinishedCellsAndWritesTables) {
  const std::string dir = temp_dir("sweep");
  const std::string grid = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/needle_reach.toml";
  const CommandResult first = run("sweep --grid " + grid + " --profile smoke --results " + dir + " --jobs 2");
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_NE(first.out.find("12 cells: 0 cached, 12 computed, 0 failed"), std::string::npos) << first.out;
  const std::string results = read_file(dir + "/results.csv");
  const CommandResult second = run("sweep --grid " + grid + " --profile smoke --results " + dir + " --jobs 2");
  ASSERT_EQ(second.exit_code, 0) << second.out;
  EXPECT_NE(second.out.find("12 cells: 12 cached, 0 computed, 0 failed"), std::string::npos) << second.out;
  EXPECT_EQ(read_file(dir + "/results.csv"), results);
  const std::string latex = read_file(dir + "/tables/needle_reach.tex");
  EXPECT_NE(latex.find("\\toprule"), std::string::npos);
  EXPECT_NE(latex.find("paper 1.00"), std::string::npos) << latex;
  EXPECT_TRUE(file_exists(dir + "/tables/needle_reach.csv"));
}

}  // namespace
}  // namespace dspbench
