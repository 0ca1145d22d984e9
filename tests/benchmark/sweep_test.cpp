// The harness: grid files, the cell cache, resume after SIGKILL, shards, keep-going.
#include <gtest/gtest.h>

#include "report/results_table.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "benchmark/grid.hpp"
#include "benchmark/sweep.hpp"
#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/benchmark/results_text.hpp"
#include "tests/error_text.hpp"
#include "core/error.hpp"
#include "envs/env.hpp"

namespace dspbench {
namespace {

const std::string kTiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";

using test_support::CommandResult;

CommandResult run(const std::string& args) { return test_support::run_dspbench(args); }
std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_sweep_" + name); }

using test_support::results_without_wall_time;

int done_cells(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/cells", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 4 && name.substr(name.size() - 4) == ".csv" && name.find(".filter.") == std::string::npos &&
        name.find(".diagnosis.") == std::string::npos)
      ++n;
  }
  return n;
}

TEST(Grid, PaperGridDeclaresEveryArtefactAndSharesCells) {
  const Grid grid = load_grid("paper");
  const std::vector<std::pair<std::string, size_t>> expected = {
      {"baselines", 30}, {"noise_types", 72}, {"filter_modes", 36}, {"demo_counts", 60},
      {"mixes", 72},     {"filter_curves", 6}, {"thresholds", 28}, {"strict_readings", 36}, {"needle_reach", 6}};
  for (const auto& [name, count] : expected) EXPECT_EQ(grid.artefact(name).cells.size(), count) << name;
  Profile one;
  one.name = "one";
  one.seeds = {1};
  const auto cells = plan_cells(grid, one);
  size_t declared = 0;
  for (const auto& [name, count] : expected) declared += count;
  EXPECT_LT(cells.size(), declared);  // shared cells run once
  bool shared = false, type3_skipped = false;
  for (const auto& c : cells) {
    shared = shared || c.artefacts.size() >= 3;
    if (c.config.task == "NeedleReach" && c.config.noise == "type3")
      type3_skipped = c.skip_reason.find("no trajectory-level perturbation type 3") != std::string::npos;
    bool registered = false;
    for (const auto& entry : task_registry()) registered = registered || entry.name == c.config.task;
    if (!registered) {
      EXPECT_NE(c.skip_reason.find("is not registered yet"), std::string::npos) << c.config.task;
    } else if (c.config.noise.rfind("type", 0) != 0) {
      EXPECT_EQ(c.skip_reason, "") << c.config.task;
    }
    EXPECT_FALSE(c.config.filter_clean) << "the paper filters only D̃";
    if (c.config.method == "dsp" && c.config.perturbed > 0 && c.artefacts.size() == 1 && c.artefacts[0] != "thresholds" &&
        c.artefacts[0] != "strict_readings") {
      EXPECT_EQ(c.config.threshold, c.config.noise.rfind("type", 0) == 0 ? "strict" : "mean") << c.config.noise;
    }
  }
  EXPECT_TRUE(shared);
  EXPECT_TRUE(type3_skipped);
  for (size_t i = 1; i < cells.size(); ++i) EXPECT_LT(cells[i - 1].key, cells[i].key);
}

TEST(Grid, ErrorsNameTheFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      parse_grid(text, "g.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\nmixes = [[4, 0]]\n"
                    "methods = [\"dps\"]\n")
                .find("g.toml:3: unknown method 'dps'"),
            std::string::npos);
  EXPECT_NE(message("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedlPick\"]\nmixes = [[4, 0]]\n"
                    "methods = [\"bc\"]\n")
                .find("g.toml:3: unknown task 'NeedlPick'; did you mean 'NeedlePick'?"),
            std::string::npos);
  EXPECT_NE(message("[[artefact]]\nname = \"a\"\ncolour = 3\n").find("g.toml:3: unknown artefact key 'colour'"),
            std::string::npos);
  EXPECT_NE(message("[[artefact]]\nname = \"a\n").find("g.toml:2"), std::string::npos);
  EXPECT_NE(message("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\nmixes = [[4]]\n"
                    "methods = [\"bc\"]\n")
                .find("g.toml:5: each mix must be [N, Ñ]"),
            std::string::npos);
}

// The paper's filter_modes and mixes print noise_types' Type 2 values for PegTransfer's trajectory
// column and Type 1 values elsewhere: the grid declares that per task, the rows share one setting,
// and the tables built from them keep one setting with PegTransfer's type as a per-task exception.
TEST(Grid, TrajectoryCellsTakeTheirTypePerTask) {
  const Grid grid = load_grid("paper");
  for (const std::string name : {"filter_modes", "mixes"}) {
    int trajectory_cells = 0;
    for (const auto& cell : grid.artefact(name).cells) {
      if (cell.declared_noise != "trajectory") continue;
      ++trajectory_cells;
      EXPECT_EQ(cell.config.noise, cell.config.task == "PegTransfer" ? "type2" : "type1") << name << " " << cell.config.task;
      EXPECT_EQ(cell.trajectory_default, "type1");
      EXPECT_EQ(cell.trajectory_by_task, (std::map<std::string, std::string>{{"PegTransfer", "type2"}}));
      if (cell.config.task == "PegTransfer") {
        EXPECT_EQ(cell.config.noise, "type2");
      }
      EXPECT_NE(cell.paper_key.find("|Trajectory/"), std::string::npos) << cell.paper_key;
    }
    EXPECT_GT(trajectory_cells, 0) << name;
  }
  auto message = [](const std::string& block) {
    try {
      parse_grid("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\nmixes = [[4, 4]]\n"
                 "methods = [\"dsp\"]\n" + block, "g.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("noise = [\"trajectory\"]\n").find("g.toml:3: noise 'trajectory' needs 'trajectory_type'"),
            std::string::npos) << message("noise = [\"trajectory\"]\n");
  EXPECT_NE(message("noise = [\"trajectory\"]\ntrajectory_type = { NeedleReach = \"type2\" }\n")
                .find("g.toml:8: 'trajectory_type' needs a 'default' type"),
            std::string::npos);
  EXPECT_NE(message("noise = [\"trajectory\"]\ntrajectory_type = { default = \"type4\" }\n")
                .find("trajectory_type.default must be \"type1\", \"type2\" or \"type3\""),
            std::string::npos);
  EXPECT_NE(message("noise = [\"trajectory\"]\ntrajectory_type = { default = \"type1\", NeedlPick = \"type2\" }\n")
                .find("unknown task 'NeedlPick'; did you mean 'NeedlePick'?"),
            std::string::npos);
  EXPECT_NE(message("noise = [\"gaussian\"]\nfilter_clean = \"no\"\n").find("g.toml:8: 'filter_clean' must be true or false"),
            std::string::npos);
  const Grid ok = parse_grid("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\nmixes = [[4, 4]]\n"
                             "methods = [\"dsp\"]\nnoise = [\"trajectory\"]\ntrajectory_type = { default = \"type2\" }\n",
                             "g.toml");
  EXPECT_EQ(ok.artefacts[0].cells[0].config.noise, "type2");
  EXPECT_EQ(ok.artefacts[0].cells[0].config.threshold, "strict");  // the text's threshold for trajectory noise
}

TEST(Grid, ShardsPartitionTheRunnableCells) {
  Profile one;
  one.name = "one";
  one.seeds = {1, 2, 3};
  const auto cells = plan_cells(load_grid("paper"), one);
  std::multiset<std::string> seen;
  size_t runnable = 0;
  for (const auto& c : cells) runnable += c.skip_reason.empty();
  for (int i = 1; i <= 3; ++i)
    for (const auto& c : shard_cells(cells, one, i, 3))
      if (c.skip_reason.empty()) seen.insert(c.key);
  EXPECT_EQ(seen.size(), runnable);
  for (const auto& k : seen) EXPECT_EQ(seen.count(k), 1u);
  EXPECT_EQ(parse_shard("2/4"), std::make_pair(2, 4));
  EXPECT_THROW(parse_shard("0/4"), Error);
  EXPECT_THROW(parse_shard("5/4"), Error);
  EXPECT_THROW(parse_shard("2"), Error);
}

TEST(Results, RowsWithOtherColumnsAreRefusedNotWrittenMisaligned) {
  ResultRow a, b;
  a.columns = {{"task", "NeedleReach"}, {"success_rate", "1.0000"}};
  b.columns = {{"task", "NeedlePick"}, {"demo_source", "generated"}};
  EXPECT_EQ(to_csv({a, a}), "task,success_rate\nNeedleReach,1.0000\nNeedleReach,1.0000\n");
  EXPECT_NE(testing::error_text([&] { to_csv({a, b}); })
                .find("result row 1 has other columns than row 0"),
            std::string::npos);
}

TEST(Cache, PartialOrCorruptFilesAreNeverRead) {
  const std::string dir = temp_dir("cache");
  ResultRow row;
  row.columns = {{"task", "NeedleReach"}, {"success_rate", "0.5"}, {"config_hash", "abc"}};
  const std::string text = cell_file_text(row);
  write_file_atomically(dir + "/abc.csv", text);
  std::string header, line;
  ASSERT_TRUE(read_cell_file(dir + "/abc.csv", "abc", header, line));
  EXPECT_EQ(line, "NeedleReach,0.5,abc");
  EXPECT_FALSE(read_cell_file(dir + "/abc.csv", "abd", header, line));  // a file under the wrong key
  for (size_t cut : {size_t(0), size_t(5), text.find('\n') + 1, text.size() - 3}) {
    write_file_atomically(dir + "/abc.csv", text.substr(0, cut));
    EXPECT_FALSE(read_cell_file(dir + "/abc.csv", "abc", header, line)) << cut;
  }
  std::string flipped = text;
  flipped[flipped.find("0.5")] = '9';  // a changed byte, header line intact
  write_file_atomically(dir + "/abc.csv", flipped);
  EXPECT_FALSE(read_cell_file(dir + "/abc.csv", "abc", header, line));
  write_file_atomically(dir + "/abc.csv", text + "x");
  EXPECT_FALSE(read_cell_file(dir + "/abc.csv", "abc", header, line));

  // As the sweep writes them now: plain CSV with a sidecar.
  const std::string body = to_csv({row});
  file_format::write_sealed(dir + "/new.csv", "cell", body);
  EXPECT_EQ(read_file(dir + "/new.csv"), body);
  ASSERT_TRUE(read_cell_file(dir + "/new.csv", "abc", header, line));
  EXPECT_EQ(line, "NeedleReach,0.5,abc");
  write_file_atomically(dir + "/new.csv", body.substr(0, body.size() - 3));  // the sidecar no longer matches
  EXPECT_FALSE(read_cell_file(dir + "/new.csv", "abc", header, line));
  write_file_atomically(dir + "/new.csv", body);
  std::filesystem::remove(dir + "/new.csv.meta.json");  // its sidecar lost
  EXPECT_FALSE(read_cell_file(dir + "/new.csv", "abc", header, line));
  // A newer format is not overwritten: reading it stops the sweep.
  std::string newer = file_format::sidecar_text("cell", body);
  newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 9");
  write_file_atomically(dir + "/new.csv.meta.json", newer);
  EXPECT_NE(testing::error_text([&] { read_cell_file(dir + "/new.csv", "abc", header, line); })
                .find("cell format v9, written by a newer dspbench"),
            std::string::npos);
}

TEST(Sweep, DryRunCountsRunnableAndSkippedPerArtefact) {
  const CommandResult r = run("sweep --grid " + kTiny + " --profile smoke --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("small"), std::string::npos) << r.out;
  // 3 unique runnable cells × 2 seeds; curves: dsp gaussian (shared), dp type1 run, dsp type3 skipped.
  EXPECT_NE(r.out.find("8 cells (cell x seed, each shared cell counted once): 6 runnable, 2 skipped"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("CPU-hours"), std::string::npos);
  EXPECT_NE(r.out.find("NeedleReach has no trajectory-level perturbation type 3"), std::string::npos) << r.out;
  const CommandResult paper = run("sweep --grid paper --profile paper --dry-run");
  ASSERT_EQ(paper.exit_code, 0) << paper.out;
  EXPECT_NE(paper.out.find("thresholds"), std::string::npos) << paper.out;
  const CommandResult bad = run("sweep --grid paper --profile smoke --only baseline --dry-run");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("did you mean 'baselines'?"), std::string::npos) << bad.out;
}

// One uninterrupted run, a run killed with SIGKILL and resumed, and two shards into one
// directory give the same results.csv (apart from wall_seconds).
TEST(Sweep, KilledAndResumedAndShardedRunsMatchOneUninterruptedRun) {
  const std::string base = "sweep --grid " + kTiny + " --profile smoke --jobs 1 --results ";
  const std::string whole = temp_dir("whole");
  const CommandResult first = run(base + whole);
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_NE(first.out.find("8 cells: 0 cached, 6 computed, 0 failed, 2 skipped"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("skipped: task=NeedleReach method=dsp"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("[6/6] elapsed"), std::string::npos) << first.out;
  const std::string expected = results_without_wall_time(whole);
  EXPECT_EQ(std::count(expected.begin(), expected.end(), '\n'), 7);
  EXPECT_TRUE(file_exists(whole + "/artefacts/small.csv"));
  EXPECT_TRUE(file_exists(whole + "/artefacts/curves.data.csv"));

  // Killed after two cells, at an arbitrary point of the third.
  const std::string killed = temp_dir("killed");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(DSPBENCH_BINARY, DSPBENCH_BINARY, "sweep", "--grid", kTiny.c_str(), "--profile", "smoke", "--jobs", "1",
            "--quiet", "--results", killed.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (done_cells(killed) < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it was killed";
  const int before = done_cells(killed);
  EXPECT_GE(before, 2);
  EXPECT_LT(before, 6);
  const CommandResult resumed = run(base + killed);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find(std::to_string(before) + " cached, " + std::to_string(6 - before) + " computed"),
            std::string::npos)
      << resumed.out;
  EXPECT_EQ(results_without_wall_time(killed), expected);

  // A corrupt cell file is recomputed, not read.
  std::string victim;
  for (const auto& e : std::filesystem::directory_iterator(killed + "/cells"))
    if (e.path().extension() == ".csv" && e.path().string().find(".filter.") == std::string::npos &&
        e.path().string().find(".diagnosis.") == std::string::npos)
      victim = e.path().string();
  const std::string text = read_file(victim);
  write_file_atomically(victim, text.substr(0, text.size() / 2));
  const CommandResult repaired = run(base + killed);
  ASSERT_EQ(repaired.exit_code, 0) << repaired.out;
  EXPECT_NE(repaired.out.find("5 cached, 1 computed, 0 failed, 2 skipped, 1 corrupt files recomputed"),
            std::string::npos)
      << repaired.out;
  EXPECT_EQ(results_without_wall_time(killed), expected);

  // Two shards into one directory; the second to finish writes the complete results.csv.
  const std::string sharded = temp_dir("sharded");
  const CommandResult one = run(base + sharded + " --shard 1/2");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_NE(one.out.find("3 computed"), std::string::npos) << one.out;
  const CommandResult two = run(base + sharded + " --shard 2/2");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  EXPECT_EQ(results_without_wall_time(sharded), expected);
  const CommandResult collect = run(base + sharded + " --collect");
  ASSERT_EQ(collect.exit_code, 0) << collect.out;
  EXPECT_NE(collect.out.find("0 missing"), std::string::npos) << collect.out;
  EXPECT_EQ(results_without_wall_time(sharded), expected);
  const CommandResult report = run("report --grid " + kTiny + " --profile smoke --only small --results " + sharded);
  EXPECT_EQ(report.exit_code, 0) << report.out;
}

TEST(Sweep, KeepsGoingPastAFailedCellAndListsIt) {
  const std::string dir = temp_dir("failing");
  const CommandResult r = test_support::run_hooks_argv(
      {"sweep", "--grid", kTiny, "--profile", "smoke", "--jobs", "2", "--only", "small", "--results", dir},
      {"DSPBENCH_SWEEP_FAIL=method=bc"});
  const std::string& out = r.out;
  EXPECT_EQ(r.exit_code, 4) << out;
  EXPECT_NE(out.find("4 cells: 0 cached, 2 computed, 2 failed, 0 skipped"), std::string::npos) << out;
  EXPECT_NE(out.find("failed: task=NeedleReach method=bc clean=3 perturbed=3 noise=gaussian threshold=none mode=none seed=1"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("seed=2: injected failure"), std::string::npos) << out;
}

}  // namespace
}  // namespace dspbench
