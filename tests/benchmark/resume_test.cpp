// Mid-cell resume (core/snapshot.hpp, CellStore::resume_path): a cell killed after a checkpoint
// continues from its snapshot to the same row, curve and filter log as a run never interrupted,
// and a snapshot that cannot be used is reported and ignored.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "core/atomic_file.hpp"
#include "core/cell_store.hpp"
#include "core/file_format.hpp"
#include "core/profile.hpp"
#include "core/snapshot.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/benchmark/results_text.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;

// Checkpoints at steps 3, 6, 9 and 12; DSP's stage 1 ends at 6, and its filter-log windows close
// every 2 stage-2 steps, so a snapshot at 9 holds a window still open.
const char* kProfile = R"(name = "resume_tiny"
description = "mid-cell resume tests"
seeds = [1]
eval_episodes = 2
batch_size = 16
hidden_dim = 32
emb_dim = 16
eval_every = 3
[method.bc]
steps = 12
[method.dp]
steps = 12
[method.dsp]
stage1_steps = 6
stage2_steps = 6
filter_log_every = 2
)";
const std::string kGrid = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/resume.toml";
constexpr const char* kResumedMark = "resumed_from_step=";

// `text` without its "resumed_from_step=<digits>;" marks (std::regex trips GCC 12's
// maybe-uninitialized warning in the sanitizer build); `marks` counts them.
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

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_resume_" + name); }

std::string write_profile(const std::string& dir) {
  const std::string path = dir + "/resume_tiny.toml";
  write_file_atomically(path, kProfile);
  return path;
}

// results.csv with wall_seconds blanked and the resume marks of method_options removed.
std::string comparable_results(const std::string& dir) {
  return without_resume_marks(test_support::results_without_wall_time(dir));
}

// Every file of results/cells/ whose name ends in `suffix`, by name, with its bytes.
std::vector<std::pair<std::string, std::string>> cell_files(const std::string& dir, const std::string& suffix) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/cells")) {
    const std::string name = e.path().filename().string();
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      files.emplace_back(name, read_file(e.path().string()));
  }
  std::sort(files.begin(), files.end());
  return files;
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The whole path through the executables: each cell of the grid is killed once right after the
// snapshot of one of its checkpoints (the test build's cell.interrupt hook), then one sweep
// without the hook continues them all. The points cover every method family, the last step (no
// training left), DSP's stage 1 ending right at the snapshot (offline: the scoring pass still to
// come), and stage 2 with an open filter window and the offline keep mask.
TEST(Resume, CellsKilledAfterACheckpointContinueToTheUninterruptedResults) {
  const std::string whole = temp_dir("whole"), killed = temp_dir("killed");
  const std::string profile = write_profile(temp_dir("profile"));
  const std::string sweep = "sweep --grid " + kGrid + " --profile " + profile + " --jobs 1 --results ";
  const CommandResult first = test_support::run_dspbench(sweep + whole);
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_NE(first.out.find("6 cells: 0 cached, 6 computed, 0 failed"), std::string::npos) << first.out;
  EXPECT_TRUE(cell_files(whole, CellStore::kResumeSuffix).empty()) << "a snapshot outlived its row";

  const std::vector<std::pair<std::string, int>> interrupts = {{"bc", 12},        {"dp", 3},
                                                              {"dsp_online", 9}, {"dsp_offline", 9},
                                                              {"dsp_offline_strict", 6}, {"dsp_oracle", 6}};
  for (const auto& [artefact, step] : interrupts) {
    const std::string hook = "DSPBENCH_FAULT=cell.interrupt@" + std::to_string(step);
    const CommandResult r =
        test_support::run_dspbench(sweep + killed + " --only " + artefact, hook, DSPBENCH_HOOKS_BINARY);
    EXPECT_EQ(r.exit_code, 137) << artefact << "\n" << r.out;
    EXPECT_NE(r.out.find("cell.interrupt@" + std::to_string(step) + ": ending the process after its snapshot"),
              std::string::npos)
        << r.out;
  }
  EXPECT_EQ(cell_files(killed, CellStore::kResumeSuffix).size(), interrupts.size());
  EXPECT_TRUE(cell_files(killed, CellStore::kRowSuffix).empty()) << "a killed cell wrote its row";

  const CommandResult resumed = test_support::run_dspbench(sweep + killed);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("6 cells: 0 cached, 6 computed, 0 failed"), std::string::npos) << resumed.out;
  EXPECT_EQ(count_of(resumed.out, "dspbench: resuming from snapshot '" + killed + "/cells/"), interrupts.size())
      << resumed.out;
  EXPECT_TRUE(cell_files(killed, CellStore::kResumeSuffix).empty()) << "a snapshot outlived its row";

  // The rows say where they resumed; apart from that (and wall time) they are the same bytes.
  const std::string rows = file_format::read_sealed(killed + "/results.csv", "results");
  for (const int step : {12, 3, 9, 6})
    EXPECT_NE(rows.find("resumed_from_step=" + std::to_string(step) + ";"), std::string::npos) << step;
  int marks = 0;
  without_resume_marks(rows, &marks);
  EXPECT_EQ(marks, 6);
  EXPECT_EQ(comparable_results(killed), comparable_results(whole));
  for (const std::string suffix : {".curve.csv", ".curve.csv.meta.json", ".filter.csv", ".filter.csv.meta.json"}) {
    const auto expected = cell_files(whole, suffix);
    EXPECT_EQ(expected.size(), suffix.find("curve") != std::string::npos ? 6u : 3u) << suffix;
    EXPECT_EQ(cell_files(killed, suffix), expected) << suffix;
  }
}

// In process: run_cell with a snapshot path, against a plain run_cell.
class BadSnapshot : public ::testing::Test {
 protected:
  static CellConfig config(uint64_t seed = 1) {
    CellConfig c;
    c.task = "NeedleReach";
    c.method = "dsp";
    c.clean = 2;
    c.perturbed = 2;
    c.noise = "gaussian";
    c.seed = seed;
    return c;
  }
  const Profile profile = parse_profile(kProfile, "resume_tiny.toml");
  // Its own directory per test: ctest -j runs the tests of one fixture side by side.
  const std::string dir = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string path = dir + "/cell.resume";

  // The row without wall_seconds, the curve and the filter log, as text.
  static std::string result(const CellRun& run) {
    std::string out;
    for (const auto& [k, v] : run.row.columns)
      if (k != "wall_seconds") out += k + "=" + v + "\n";
    return out + curve_csv(run.curve) + filter_log_csv(run.filter_log);
  }
  CellRun run_capturing_stderr(std::string& err) {
    ::testing::internal::CaptureStderr();
    CellRun run = run_cell(config(), profile, 1, nullptr, path);
    err = ::testing::internal::GetCapturedStderr();
    return run;
  }
};

TEST_F(BadSnapshot, AnUnusableSnapshotIsReportedAndTheCellTrainsFromStepZeroToTheSameResult) {
  const std::string expected = result(run_cell(config(), profile, 1));
  std::string err;
  EXPECT_EQ(result(run_capturing_stderr(err)), expected) << err;
  ASSERT_TRUE(file_exists(path)) << "no snapshot written at the checkpoints";
  const std::string good = read_file(path);
  // The snapshot of the last checkpoint: resuming it trains nothing more and says so.
  const CellRun at_end = run_capturing_stderr(err);
  EXPECT_NE(at_end.row.get("method_options").find("resumed_from_step=12;"), std::string::npos);
  EXPECT_NE(err.find("resuming from snapshot '" + path + "' after training step 12"), std::string::npos) << err;
  EXPECT_EQ(without_resume_marks(result(at_end)), expected);

  // Another cell's snapshot, and one whose header is sound but whose method part is short.
  run_cell(config(2), profile, 1, nullptr, path);
  const std::string foreign = read_file(path);
  const std::string key = cell_key(config(), profile), other_key = cell_key(config(2), profile);
  SnapshotWriter short_state;
  CurvePoint point;
  point.step = 3;
  short_state(key, 3, std::vector<CurvePoint>{point});
  write_snapshot(path, short_state);
  const std::string short_method_part = read_file(path);
  std::string other_version = good;
  other_version[std::string("dspbench snapshot\n").size()] = 2;
  std::string flipped = good;
  flipped[flipped.size() - 5] ^= 0x20;

  const std::vector<std::pair<std::string, std::string>> cases = {
      {good.substr(0, good.size() / 2), "truncated: "},
      {good.substr(0, 20), "truncated inside its header (20 bytes)"},
      {good + "x", "too long: "},
      {flipped, "checksum mismatch (the file is damaged)"},
      {other_version, "format version 2, this build reads 1"},
      {"", "not a dspbench snapshot"},
      {"step,episodes\n3,2\n", "not a dspbench snapshot"},
      {foreign, "written for cell " + other_key + ", not " + key},
      {short_method_part, "truncated: a number of "},
  };
  for (const auto& [content, reason] : cases) {
    write_file_atomically(path, content);
    const CellRun run = run_capturing_stderr(err);
    EXPECT_EQ(result(run), expected) << reason;
    EXPECT_EQ(run.row.get("method_options").find("resumed_from_step"), std::string::npos) << reason;
    EXPECT_NE(err.find("dspbench: ignoring snapshot '" + path + "': " + reason), std::string::npos)
        << "expected '" << reason << "' in: " << err;
    EXPECT_NE(err.find("; the cell trains from step 0"), std::string::npos) << err;
  }
}

// A profile without checkpoints writes no snapshot.
TEST_F(BadSnapshot, NoSnapshotWithoutCheckpoints) {
  Profile plain = profile;
  plain.eval_every = 0;
  const CellRun run = run_cell(config(), plain, 1, nullptr, path);
  EXPECT_TRUE(run.curve.empty());
  EXPECT_FALSE(file_exists(path));
}

}  // namespace
}  // namespace dspbench
