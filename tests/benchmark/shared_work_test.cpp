// Work the cells of a sweep share, done once (benchmark/shared_work.hpp), leaves every row as it
// was: a stage 1 trained once per group, dp(N, 0)'s row from dsp(N, 0)'s run, demonstrations
// generated once per set. Each is checked against the cells run on their own, byte for byte
// (wall_seconds apart), in process and through the executables (--jobs, --shard, --collect, a
// kill and a resume).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "benchmark/demo_cache.hpp"
#include "benchmark/grid.hpp"
#include "benchmark/shared_work.hpp"
#include "benchmark/sweep.hpp"
#include "core/atomic_file.hpp"
#include "core/cell_store.hpp"
#include "core/file_format.hpp"
#include "core/method.hpp"
#include "data/demonstrations.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/benchmark/results_text.hpp"
#include "tests/data/demo_compare.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;

// DSP's two stages add up to dp's steps (4 + 8 = 12), unevenly, with a checkpoint at the end of
// stage 1 (step 4) and one inside stage 2.
const char* kProfile = R"(name = "shared_tiny"
description = "shared work tests"
seeds = [1]
eval_episodes = 2
batch_size = 16
hidden_dim = 32
emb_dim = 16
eval_every = 4
[method.bc]
steps = 12
[method.dp]
steps = 12
[method.dsp]
stage1_steps = 4
stage2_steps = 8
filter_log_every = 2
)";
const std::string kGrid = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/shared.toml";

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_shared_" + name); }

Profile tiny(int eval_every = 4) {
  Profile p = parse_profile(kProfile, "shared_tiny.toml");
  p.eval_every = eval_every;
  return p;
}

std::string write_profile(const std::string& dir) {
  const std::string path = dir + "/shared_tiny.toml";
  write_file_atomically(path, kProfile);
  return path;
}

CellConfig cell(const std::string& method, int clean, int perturbed, const std::string& threshold = "mean",
                const std::string& mode = "online", uint64_t seed = 1) {
  CellConfig c;
  c.task = "NeedleReach";
  c.method = method;
  c.clean = clean;
  c.perturbed = perturbed;
  c.noise = perturbed > 0 ? "gaussian" : "none";
  c.threshold = threshold;
  c.mode = mode;
  c.seed = seed;
  return c;
}

// Everything a cell writes, as text: the row without wall_seconds, the curve, the filter log and
// the method's own files.
std::string written(const CellRun& run) {
  std::string out;
  for (const auto& [k, v] : run.row.columns)
    if (k != "wall_seconds") out += k + "=" + v + "\n";
  out += curve_csv(run.curve) + filter_log_csv(run.filter_log);
  for (const auto& log : run.logs) out += log.suffix + "/" + log.kind + "\n" + log.body;
  return out;
}

std::vector<CellRun> run_with(const CellConfig& config, const Profile& profile, const CellSharing& sharing,
                              const std::string& snapshot = "") {
  return run_cells(config, profile, 1, snapshot, sharing);
}

// The claim behind the twin rows, in the runs themselves: dsp on clean data only trains dp's
// model, bit for bit, when its stages add up to dp's steps. Only the method's own columns differ.
TEST(SharedWork, DspOnCleanDataOnlyIsDpOnCleanDataBitForBit) {
  for (const int every : {4, 0}) {
    const Profile profile = tiny(every);
    const CellRun dp = run_cell(cell("dp", 4, 0), profile, 1);
    const CellRun dsp = run_cell(cell("dsp", 4, 0), profile, 1);
    ASSERT_EQ(dp.row.get("status"), "ok");
    EXPECT_EQ(dp.row.get("train_steps"), "12");
    EXPECT_EQ(dp.curve.size(), every ? 3u : 0u);
    const std::set<std::string> own = {"method", "threshold", "mode", "config_hash", "method_options",
                                       "stage2_kept_fraction", "wall_seconds"};
    ASSERT_EQ(dp.row.columns.size(), dsp.row.columns.size());
    for (size_t i = 0; i < dp.row.columns.size(); ++i) {
      const auto& [name, value] = dp.row.columns[i];
      if (own.count(name)) continue;
      EXPECT_EQ(value, dsp.row.columns[i].second) << name << " (eval_every " << every << ")";
    }
    EXPECT_EQ(dsp.row.get("stage2_kept_fraction"), "1.0000");  // everything kept: nothing to filter
    EXPECT_EQ(curve_csv(dp.curve), curve_csv(dsp.curve));
    EXPECT_TRUE(dsp.filter_log.empty());
    EXPECT_TRUE(dsp.logs.empty());

    // So one run gives both rows, each exactly as its own run writes it.
    CellSharing sharing;
    sharing.twins = {cell("dp", 4, 0)};
    const std::vector<CellRun> both = run_with(cell("dsp", 4, 0), profile, sharing);
    ASSERT_EQ(both.size(), 2u);
    EXPECT_EQ(written(both[0]), written(dsp)) << "eval_every " << every;
    EXPECT_EQ(written(both[1]), written(dp)) << "eval_every " << every;
  }
  // Only then.
  const Profile profile = tiny();
  EXPECT_TRUE(gives_row_of(cell("dsp", 4, 0, "strict", "offline"), cell("dp", 4, 0), profile));
  EXPECT_FALSE(gives_row_of(cell("dsp", 4, 0), cell("dp", 4, 0), load_profile("smoke")));  // 40 + 40 steps against 60
  CellConfig filter_clean = cell("dsp", 4, 0);
  filter_clean.filter_clean = true;  // stage 2 filters D
  EXPECT_FALSE(gives_row_of(filter_clean, cell("dp", 4, 0), profile));
  EXPECT_FALSE(gives_row_of(cell("dsp", 4, 2), cell("dp", 4, 2), profile));
  EXPECT_FALSE(gives_row_of(cell("dsp", 4, 0), cell("dp", 3, 0), profile));
  EXPECT_FALSE(gives_row_of(cell("dsp", 4, 0, "mean", "online", 2), cell("dp", 4, 0), profile));
  EXPECT_FALSE(gives_row_of(cell("dsp_oracle", 4, 0), cell("dp", 4, 0), profile));
}

// The cells of one stage 1 (thresholds, modes, dsp_oracle) each started from the state of the
// first one's stage 1 write what they write on their own.
TEST(SharedWork, CellsOfOneStage1StartFromItsStateToTheirOwnRows) {
  const std::vector<CellConfig> group = {cell("dsp", 3, 3), cell("dsp", 3, 3, "strict", "offline"),
                                         cell("dsp", 3, 3, "otsu", "online"), cell("dsp_oracle", 3, 3)};
  for (const int every : {4, 0}) {
    const Profile profile = tiny(every);
    std::vector<std::string> alone;
    for (const CellConfig& c : group) alone.push_back(written(run_cell(c, profile, 1)));
    // The first trains it, the others start from it; and again with dsp_oracle first.
    for (const size_t first : {size_t{0}, size_t{3}}) {
      Stage1State stage1;
      CellSharing keep;
      keep.keep_stage1 = &stage1;
      const CellRun leader = run_with(group[first], profile, keep).front();
      EXPECT_EQ(written(leader), alone[first]);
      EXPECT_FALSE(leader.from_shared_stage1);
      ASSERT_EQ(stage1.step, 4) << "no state kept at the end of stage 1";
      EXPECT_EQ(stage1.curve.size(), every ? 1u : 0u);
      for (size_t i = 0; i < group.size(); ++i) {
        if (i == first) continue;
        CellSharing start;
        start.stage1 = &stage1;
        const CellRun member = run_with(group[i], profile, start).front();
        EXPECT_TRUE(member.from_shared_stage1);
        EXPECT_EQ(written(member), alone[i]) << group[i].method << " " << group[i].threshold << " " << group[i].mode
                                             << " from " << group[first].method << ", eval_every " << every;
      }
    }
  }
  // The state is what the member continues from: another seed's stage 1 gives another row.
  const Profile profile = tiny();
  Stage1State other;
  CellSharing keep;
  keep.keep_stage1 = &other;
  run_with(cell("dsp", 3, 3, "mean", "online", 2), profile, keep);
  CellSharing start;
  start.stage1 = &other;
  EXPECT_NE(written(run_with(group[1], profile, start).front()), written(run_cell(group[1], profile, 1)));
}

// A member's own snapshot, when it has got further than the shared stage 1, is where it continues
// (a kill inside its stage 2), and its row says so as a resumed row does.
TEST(SharedWork, AMembersOwnSnapshotPastStage1IsUsedInstead) {
  const Profile profile = tiny();
  const std::string dir = temp_dir("own_snapshot");
  const std::string snapshot = dir + "/cell.resume";
  const CellConfig member = cell("dsp", 3, 3, "strict", "offline");
  const std::string alone = written(run_cell(member, profile, 1, nullptr, snapshot));  // leaves its step-12 snapshot
  Stage1State stage1;
  CellSharing keep;
  keep.keep_stage1 = &stage1;
  run_with(cell("dsp", 3, 3), profile, keep);
  CellSharing start;
  start.stage1 = &stage1;
  ::testing::internal::CaptureStderr();
  const CellRun run = run_with(member, profile, start, snapshot).front();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("resuming from snapshot '" + snapshot + "' after training step 12"), std::string::npos) << err;
  EXPECT_FALSE(run.from_shared_stage1);
  std::string row = written(run);
  const std::string mark = "resumed_from_step=12;";
  ASSERT_NE(row.find(mark), std::string::npos);
  row.erase(row.find(mark), mark.size());
  EXPECT_EQ(row, alone);
}

TEST(SharedWork, Stage1KeysNameEverythingStage1Reads) {
  const Profile profile = tiny();
  const std::string key = stage1_key(cell("dsp", 3, 3), profile);
  EXPECT_EQ(stage1_key(cell("dsp", 3, 3, "strict", "offline"), profile), key);
  EXPECT_EQ(stage1_key(cell("dsp_oracle", 3, 3), profile), key);
  EXPECT_EQ(stage1_key(cell("dp", 3, 3), profile), "");
  EXPECT_EQ(stage1_key(cell("bc", 3, 3), profile), "");
  std::vector<CellConfig> others = {cell("dsp", 2, 3), cell("dsp", 3, 2), cell("dsp", 3, 3, "mean", "online", 2)};
  others.push_back(cell("dsp", 3, 3));
  others.back().noise = "uniform";
  others.push_back(cell("dsp", 3, 3));
  others.back().filter_clean = true;
  for (const CellConfig& c : others) EXPECT_NE(stage1_key(c, profile), key) << cell_key(c, profile);
  // Every profile key, the readings of [method.dsp] and the data's choices among them, and the
  // products' precision (a bf16 stage 1 is never an fp32 group's).
  for (const std::string extra : {"[method.dsp]\nerror = \"no_jaw\"\n", "[method.dsp]\nnormalizer = \"clean\"\n",
                                  "[method.dsp]\nscore_sampler = \"ddim\"\n", "[method.dsp]\nerror_samples = 3\n",
                                  "perturbed_kept = \"successful\"\n", "temperature = 0.5\n",
                                  "precision = \"bf16\"\n"}) {
    std::string text = kProfile;
    const bool top_level = extra.rfind("[", 0) != 0;
    if (top_level) text.insert(text.find("[method.bc]"), extra);
    else text.replace(text.find("[method.dsp]\n"), 13, extra);
    const Profile changed = parse_profile(text, "changed.toml");
    EXPECT_NE(stage1_key(cell("dsp", 3, 3), changed), key) << extra;
  }
}

// The planned jobs: a group per stage 1, its twin with it, every other cell alone; shards deal
// jobs, never parts of one.
TEST(SharedWork, JobsGroupCellsThatShareWorkAndShardsNeverSplitThem) {
  Profile profile = tiny();
  profile.seeds = {1, 2};
  const auto cells = plan_cells(load_grid(kGrid), profile);
  ASSERT_EQ(cells.size(), 20u);
  const auto jobs = plan_jobs(cells, profile);
  // Per seed: the group of five, dsp with D filtered, dsp(4, 0) with dp(4, 0), bc and dp at (2, 2).
  EXPECT_EQ(jobs.size(), 10u);
  std::multiset<size_t> sizes;
  int twins = 0;
  std::set<size_t> seen;
  for (const SharedJob& job : jobs) {
    sizes.insert(job.cells.size());
    for (size_t i : job.cells) EXPECT_TRUE(seen.insert(i).second);
    for (const auto& twin : job.twins) {
      ++twins;
      EXPECT_TRUE(seen.insert(twin.second).second);
      EXPECT_EQ(cells[twin.second].config.method, "dp");
      EXPECT_EQ(cells[twin.first].config.method, "dsp");
      EXPECT_NE(std::find(job.cells.begin(), job.cells.end(), twin.first), job.cells.end());
    }
    for (size_t i : job.cells) {
      EXPECT_EQ(stage1_key(cells[i].config, profile), stage1_key(cells[job.cells.front()].config, profile));
      EXPECT_EQ(cells[i].config.seed, cells[job.cells.front()].config.seed);
    }
  }
  EXPECT_EQ(seen.size(), cells.size());
  EXPECT_EQ(sizes.count(5), 2u);
  EXPECT_EQ(twins, 2);
  // Without twins (smoke: 40 + 40 DSP steps against 60) dp(4, 0) is a job of its own.
  Profile smoke = load_profile("smoke");
  EXPECT_EQ(plan_jobs(plan_cells(load_grid(kGrid), smoke), smoke).size(), 12u);

  for (const int count : {2, 3}) {
    std::map<std::string, int> shard_of;
    for (int index = 1; index <= count; ++index)
      for (const auto& c : shard_cells(cells, profile, index, count)) EXPECT_TRUE(shard_of.emplace(c.key, index).second);
    EXPECT_EQ(shard_of.size(), cells.size());
    for (const SharedJob& job : jobs) {
      const int shard = shard_of[cells[job.cells.front()].key];
      for (size_t i : job.cells) EXPECT_EQ(shard_of[cells[i].key], shard);
      for (const auto& twin : job.twins) EXPECT_EQ(shard_of[cells[twin.second].key], shard);
    }
  }

  // The cost model counts the shared work once: four stage 1s and one dp run fewer per seed, and
  // two demonstration sets per seed instead of one per cell (the twin asks for none).
  const SharedCost cost = shared_cost(cells, profile);
  EXPECT_EQ(cost.stage1_groups, 2);
  EXPECT_EQ(cost.stage1_saved, 8);
  EXPECT_EQ(cost.twins, 2);
  EXPECT_EQ(cost.demo_sets, 4);
  EXPECT_EQ(cost.demo_cells, 20);
  const CostParts dsp = estimated_cost_parts(cell("dsp", 3, 3), profile);
  EXPECT_GT(dsp.stage1, 0);
  EXPECT_NEAR(cost.stage1_seconds, 8 * dsp.stage1, 1e-9);
  EXPECT_LT(cost.seconds(), cost.cells_seconds);
}

// The cache gives every cell what generating its own gives, generates each set once, frees each
// after its last cell, and past its byte budget drops (and later regenerates) the sets no cell is
// reading, to the same bytes.
TEST(SharedWork, TheDemonstrationCacheGivesEachCellItsOwnSet) {
  Profile profile = tiny();
  profile.seeds = {1, 2};
  const auto cells = plan_cells(load_grid(kGrid), profile);
  for (const size_t budget : {size_t{1} << 30, size_t{1}}) {
    DemoCache cache(profile, budget);
    for (const auto& c : cells) cache.expect(c.config);
    for (const auto& c : cells) {
      test_support::expect_same_demos(cache.demos(c.config, 1), generate_demonstrations(demo_options_for(c.config, profile, 1)),
                                      c.key);
      cache.done(c.config);
    }
    const DemoCache::Counts counts = cache.counts();
    EXPECT_EQ(counts.served, 20);
    EXPECT_EQ(counts.own, 0);
    if (budget > 1) {
      EXPECT_EQ(counts.generated, 4);  // D and D~ per seed
      EXPECT_EQ(counts.evicted, 0);
    } else {
      EXPECT_GT(counts.evicted, 0);
      EXPECT_EQ(counts.generated, 4 + counts.evicted);
    }
    EXPECT_EQ(cache.bytes(), 0u) << "a set outlived its last cell";
  }
  // A cell nobody announced, or one asking more than the set holds, generates its own.
  DemoCache cache(profile, size_t{1} << 30);
  cache.expect(cell("dp", 2, 2));
  test_support::expect_same_demos(cache.demos(cell("dp", 3, 2), 1),
                                  generate_demonstrations(demo_options_for(cell("dp", 3, 2), profile, 1)), "more");
  test_support::expect_same_demos(cache.demos(cell("dp", 2, 2, "mean", "online", 5), 1),
                                  generate_demonstrations(demo_options_for(cell("dp", 2, 2, "mean", "online", 5), profile, 1)),
                                  "other seed");
  EXPECT_EQ(cache.counts().own, 2);
}

// Every file of results/cells/ but the row files (whose sidecars seal wall_seconds), by name.
std::vector<std::pair<std::string, std::string>> cell_files(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/cells")) {
    const std::string name = e.path().filename().string();
    const size_t dot = name.find('.');
    const std::string suffix = dot == std::string::npos ? "" : name.substr(dot);
    if (suffix == ".csv" || suffix == ".csv.meta.json") continue;
    files.emplace_back(name, read_file(e.path().string()));
  }
  std::sort(files.begin(), files.end());
  return files;
}

size_t count_of(const std::vector<std::pair<std::string, std::string>>& files, const std::string& suffix) {
  return static_cast<size_t>(std::count_if(files.begin(), files.end(), [&](const auto& f) {
    return f.first.size() > suffix.size() && f.first.compare(f.first.size() - suffix.size(), suffix.size(), suffix) == 0;
  }));
}

// The grid run with and without sharing: every row, curve, filter log and diagnosis the same.
TEST(SharedWork, ASweepWritesTheSameFilesWithAndWithoutSharing) {
  Profile twin_profile = tiny();
  twin_profile.seeds = {1, 2};
  for (const Profile& profile : {twin_profile, load_profile("smoke")}) {
    const Grid grid = load_grid(kGrid);
    const auto cells = plan_cells(grid, profile);
    std::vector<std::string> dirs;
    std::vector<SweepSummary> summaries;
    for (const bool share : {false, true}) {
      SweepOptions options;
      options.results_dir = temp_dir(profile.name + (share ? "_shared" : "_alone"));
      options.quiet = true;
      options.share_work = share;
      options.jobs = share ? 2 : 1;
      summaries.push_back(run_sweep(cells, cells, profile, options));
      dirs.push_back(options.results_dir);
      EXPECT_EQ(summaries.back().computed, 20) << profile.name;
      EXPECT_TRUE(summaries.back().failures.empty()) << profile.name;
    }
    const bool twins = profile.name == "shared_tiny";
    EXPECT_EQ(summaries[0].shared_stage1 + summaries[0].twin_rows, 0);
    EXPECT_EQ(summaries[0].demo_sets, 20);
    EXPECT_EQ(summaries[1].shared_stage1, 8) << profile.name;
    EXPECT_EQ(summaries[1].twin_rows, twins ? 2 : 0) << profile.name;
    EXPECT_EQ(summaries[1].demo_sets, 4) << profile.name;
    EXPECT_EQ(summaries[1].demo_cells, twins ? 18 : 20) << profile.name;
    EXPECT_EQ(test_support::results_without_wall_time(dirs[1]), test_support::results_without_wall_time(dirs[0]))
        << profile.name;
    const auto expected = cell_files(dirs[0]);
    EXPECT_EQ(count_of(expected, ".filter.csv"), 10u) << profile.name;  // the dsp cells with D~
    EXPECT_EQ(count_of(expected, ".diagnosis.csv"), 10u) << profile.name;
    EXPECT_EQ(count_of(expected, ".curve.csv"), twins ? 20u : 0u) << profile.name;
    EXPECT_EQ(count_of(expected, ".resume"), 0u) << profile.name;
    EXPECT_EQ(cell_files(dirs[1]), expected) << profile.name;
  }
}

constexpr const char* kResumedMark = "resumed_from_step=";

// `text` without its "resumed_from_step=<digits>;" marks; `marks` counts them.
std::string without_resume_marks(const std::string& text, int* marks = nullptr) {
  std::string out;
  int found = 0;
  size_t from = 0;
  for (size_t at = text.find(kResumedMark); at != std::string::npos; at = text.find(kResumedMark, from)) {
    size_t end = at + std::string(kResumedMark).size();
    while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    if (end < text.size() && text[end] == ';') ++end;
    out.append(text, from, at - from);
    from = end;
    ++found;
  }
  if (marks) *marks = found;
  return out + text.substr(from);
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Through the executables: the rows of a run that shares nothing (the test build's
// DSPBENCH_SWEEP_UNSHARED) are those of a shared run at --jobs 1 and 2, of two shards and their
// --collect, and of runs killed inside a group and resumed.
TEST(SharedWork, JobsShardsCollectAndResumeGiveTheRowsOfARunThatSharesNothing) {
  const std::string profile = write_profile(temp_dir("profile"));
  const std::string sweep = "sweep --grid " + kGrid + " --profile " + profile + " --no-paper --results ";
  const std::string alone = temp_dir("cli_alone");
  const CommandResult unshared =
      test_support::run_dspbench(sweep + alone + " --jobs 1", "DSPBENCH_SWEEP_UNSHARED=1", DSPBENCH_HOOKS_BINARY);
  ASSERT_EQ(unshared.exit_code, 0) << unshared.out;
  EXPECT_NE(unshared.out.find("10 cells: 0 cached, 10 computed, 0 failed"), std::string::npos) << unshared.out;
  EXPECT_NE(unshared.out.find("shared work: 0 cells started from a stage 1 trained once, 0 rows from another cell's "
                              "run, 10 demonstration sets generated for 10 cells"),
            std::string::npos)
      << unshared.out;
  const std::string expected = test_support::results_without_wall_time(alone);
  const auto expected_files = cell_files(alone);

  for (const std::string jobs : {"1", "2"}) {
    const std::string dir = temp_dir("cli_jobs" + jobs);
    const CommandResult r = test_support::run_dspbench(sweep + dir + " --jobs " + jobs);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("shared work: 4 cells started from a stage 1 trained once, 1 rows from another cell's run, "
                         "2 demonstration sets generated for 9 cells"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(test_support::results_without_wall_time(dir), expected) << "--jobs " << jobs;
    EXPECT_EQ(cell_files(dir), expected_files) << "--jobs " << jobs;
  }

  const std::string sharded = temp_dir("cli_sharded");
  const CommandResult one = test_support::run_dspbench(sweep + sharded + " --jobs 1 --shard 1/2");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const CommandResult two = test_support::run_dspbench(sweep + sharded + " --jobs 1 --shard 2/2");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  EXPECT_EQ(test_support::results_without_wall_time(sharded), expected);
  const CommandResult collect = test_support::run_dspbench(sweep + sharded + " --collect");
  ASSERT_EQ(collect.exit_code, 0) << collect.out;
  EXPECT_NE(collect.out.find("0 missing"), std::string::npos) << collect.out;
  EXPECT_EQ(test_support::results_without_wall_time(sharded), expected);
  EXPECT_EQ(cell_files(sharded), expected_files);

  // Killed right after the group's first cell wrote its snapshot at the end of the shared stage 1
  // (step 4), or inside its stage 2 (step 8); then one run without the hook finishes everything.
  for (const int step : {4, 8}) {
    const std::string killed = temp_dir("cli_killed_" + std::to_string(step));
    const CommandResult kill = test_support::run_dspbench(
        sweep + killed + " --jobs 1 --only group", "DSPBENCH_FAULT=cell.interrupt@" + std::to_string(step),
        DSPBENCH_HOOKS_BINARY);
    EXPECT_EQ(kill.exit_code, 137) << kill.out;
    EXPECT_EQ(count_of(kill.out, "ending the process after its snapshot"), 1u) << kill.out;
    const CommandResult resumed = test_support::run_dspbench(sweep + killed + " --jobs 1");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
    EXPECT_NE(resumed.out.find("10 cells: 0 cached, 10 computed, 0 failed"), std::string::npos) << resumed.out;
    EXPECT_EQ(count_of(resumed.out, "dspbench: resuming from snapshot"), 1u) << resumed.out;
    // Resumed at the end of stage 1, the first cell keeps the shared state again; resumed in
    // stage 2, it does not, and the next cell trains the stage for the others.
    EXPECT_NE(resumed.out.find(step == 4 ? "shared work: 4 cells started" : "shared work: 3 cells started"),
              std::string::npos)
        << resumed.out;
    int marks = 0;
    const std::string rows = test_support::results_without_wall_time(killed);
    without_resume_marks(rows, &marks);
    EXPECT_EQ(marks, 1);
    EXPECT_NE(rows.find("resumed_from_step=" + std::to_string(step) + ";"), std::string::npos);
    EXPECT_EQ(without_resume_marks(rows), expected) << "killed at step " << step;
    EXPECT_EQ(cell_files(killed), expected_files) << "killed at step " << step;
  }
}

}  // namespace
}  // namespace dspbench
