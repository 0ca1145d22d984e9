// Issue 20 ("Hardening"): each reproduction of the items 1-5, 9-11 and 13 (and the lock of
// item 12) through the real executable, with the new behaviour checked: a clean exit with a
// message naming the offender, or the correct result, and no file outside the named outputs
// changed. Arguments go to the executable as a vector (no shell), so quotes in them are data.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/dir_lock.hpp"
#include "core/file_format.hpp"
#include "core/process.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;
using test_support::run_dspbench_argv;
using test_support::run_hooks_argv;
namespace fs = std::filesystem;

const std::string kTiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_hard_" + name); }

// Every file under `dir` with its contents: "nothing else changed" is this map being equal.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out[e.path().string()] = read_file(e.path().string());
  return out;
}

std::vector<std::string> train_bc(const std::string& out) {
  return {"train", "--task", "NeedleReach", "--method", "bc", "--clean", "2", "--profile", "smoke", "--seed", "1",
          "--out", out};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// The fields of one CSV line (double-quoted fields may hold commas).
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

// name → value of the first row of a sealed results/cell CSV body.
std::map<std::string, std::string> first_row(const std::string& body) {
  std::istringstream in(body);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  const auto names = fields(header), values = fields(row);
  std::map<std::string, std::string> out;
  for (size_t i = 0; i < names.size() && i < values.size(); ++i) out[names[i]] = values[i];
  return out;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Item 1: a results directory whose name would inject a shell command gets its figures and
// runs nothing.
TEST(Hardening, PageRunsGnuplotWithoutAShellWhateverTheResultsPath) {
  const std::string root = temp_dir("shell");
  const std::string dir = root + "/q/a'; touch PWNED; echo '";
  fs::create_directories(dir + "/cells");
  report::testing::write_fake_results(dir, [](const report::testing::FakeRow& r) { return r.method == "dsp" ? 0.8 : 0.5; }, 3);
  const CommandResult r = run_dspbench_argv({"page", "--results", dir, "--reps", "200"}, {});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& e : fs::recursive_directory_iterator(root)) EXPECT_NE(e.path().filename(), "PWNED") << e.path();
  EXPECT_FALSE(fs::exists("PWNED"));
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "no gnuplot here: the figures are not exercised";
  EXPECT_TRUE(contains(r.out, "wrote: " + dir + "/report/figures/demo_counts.png")) << r.out;
  EXPECT_TRUE(file_exists(dir + "/report/figures/profiles_demo_counts.png")) << r.out;  // one profile figure per paper table
}

// Item 2: artefact names become paths; one that is not a plain name is refused when the grid is
// parsed (so --dry-run sees it), naming the file and line.
TEST(Hardening, ArtefactNamesThatWouldBePathsAreRefusedWhenTheGridIsParsed) {
  const std::string dir = temp_dir("names");
  for (const std::string name : {"../../precious", "sub/dir", ".hidden", "-x", ""}) {
    const std::string grid = dir + "/g.toml";
    std::ofstream(grid) << "[[artefact]]\nname = \"" << name
                        << "\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n  methods = [\"bc\"]\n  mixes = [[2, 0]]\n";
    for (const bool dry : {true, false}) {
      std::vector<std::string> args = {"sweep", "--grid", grid, "--profile", "smoke", "--results", dir + "/r"};
      if (dry) args.push_back("--dry-run");
      const CommandResult r = run_dspbench_argv(args);
      EXPECT_EQ(r.exit_code, 2) << name << "\n" << r.out;
      if (name.empty())
        EXPECT_TRUE(contains(r.out, grid + ":1: an artefact needs a 'name'")) << r.out;
      else
        EXPECT_TRUE(contains(r.out, grid + ":1: artefact name '" + name + "' must be 1-64 letters, digits")) << r.out;
    }
  }
  EXPECT_FALSE(fs::exists(dir + "/r"));
  EXPECT_FALSE(fs::exists(fs::path(dir).parent_path() / "precious.csv"));
}

// Item 3 (the CLI side; the temporary itself is tested in tests/core/atomic_file_test.cpp):
// --out that is a symlink is not written through.
TEST(Hardening, OutThatIsASymlinkIsNotWrittenThrough) {
  const std::string dir = temp_dir("out_link");
  write_file_atomically(dir + "/victim.txt", "precious\n");
  fs::create_symlink(dir + "/victim.txt", dir + "/row.csv");
  const CommandResult r = run_dspbench_argv(train_bc(dir + "/row.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--out '" + dir + "/row.csv' is a symbolic link; not replaced (--force replaces it)")) << r.out;
  EXPECT_EQ(read_file(dir + "/victim.txt"), "precious\n");
}

// Items 4, 5 and 13: fault injection works only in the test build and enters its cache key; a
// resumed sweep keeps cached failures as failures (exit 4) until --retry-failed; the real binary
// ignores DSPBENCH_FAULT, says so, and computes real rows carrying the Bullet version.
TEST(Hardening, FaultsNeverReachARealRunAndCachedFailuresStayFailures) {
  const std::string dir = temp_dir("poison");
  const std::vector<std::string> sweep = {"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small",
                                          "--results", dir, "--jobs", "2", "--quiet"};
  const std::vector<std::string> fault = {"DSPBENCH_FAULT=bc.loss@1"};
  CommandResult r = run_hooks_argv(sweep, fault);
  ASSERT_EQ(r.exit_code, 4) << r.out;
  EXPECT_TRUE(contains(r.out, "4 cells: 0 cached, 2 computed, 2 failed, 0 skipped")) << r.out;

  r = run_hooks_argv(sweep, fault);  // resumed: the failures are cached, and still failures
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_TRUE(contains(r.out, "4 cells: 2 cached, 0 computed, 0 failed, 0 skipped, 2 cached failures")) << r.out;
  EXPECT_TRUE(contains(r.out, "cached failure (rerun with --retry-failed): non-finite loss at training step 1")) << r.out;

  r = run_hooks_argv(with(sweep, {"--retry-failed"}), fault);  // rerun; the fault is still there
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_TRUE(contains(r.out, "4 cells: 2 cached, 0 computed, 2 failed, 0 skipped, 2 failures retried")) << r.out;

  // The real executable: the variable is ignored (and said so), nothing of the faulted run is reused.
  r = run_dspbench_argv(sweep, fault);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "DSPBENCH_FAULT is set but ignored: fault injection exists only in test builds")) << r.out;
  EXPECT_TRUE(contains(r.out, "4 cells: 0 cached, 4 computed, 0 failed, 0 skipped")) << r.out;
  const std::string results = file_format::read_sealed(dir + "/results.csv", "results");
  EXPECT_FALSE(contains(results, ",failed,")) << results;
  EXPECT_FALSE(contains(results, "test_hooks")) << results;
  const auto row = first_row(results);
  EXPECT_TRUE(std::regex_match(row.at("bullet_version"), std::regex("[1-9][0-9]*\\.[0-9]{2}"))) << row.at("bullet_version");

  // The test build parses the variable exactly: "1x" is not step 1.
  r = run_hooks_argv(train_bc(dir + "/x.csv"), {"DSPBENCH_FAULT=bc.loss@1x"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "DSPBENCH_FAULT='bc.loss@1x': the step must be a positive integer, got '1x'")) << r.out;
  EXPECT_FALSE(fs::exists(dir + "/x.csv"));
  // A real train under the variable writes a real row.
  r = run_dspbench_argv(with(train_bc(dir + "/y.csv"), {"--perturbed", "2", "--noise", "gaussian"}),
                        {"DSPBENCH_FAULT=demo.physics@5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto y = first_row(file_format::read_sealed(dir + "/y.csv", "results"));
  EXPECT_EQ(y.at("status"), "ok");
  EXPECT_EQ(y.at("demo_non_finite_episodes"), "0");
}

// Item 9: --collect that finds no finished row, and a report of a directory that does not exist,
// are errors that change nothing.
TEST(Hardening, CollectWithNoRowsAndReportOfAMissingDirectoryAreErrors) {
  const std::string dir = temp_dir("collect");
  fs::create_directories(dir + "/cells");
  file_format::write_sealed(dir + "/results.csv", "results", "task,method\nOld,bc\n");
  const auto before = snapshot(dir);
  CommandResult r = run_dspbench_argv({"sweep", "--grid", kTiny, "--profile", "smoke", "--results", dir, "--collect"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--collect: no finished cell of grid '" + kTiny + "' with profile 'smoke' in " + dir +
                                  "/cells; nothing written"))
      << r.out;
  EXPECT_EQ(snapshot(dir), before);
  EXPECT_FALSE(fs::exists(dir + "/tables"));

  const std::string missing = dir + "/nonexistent";
  r = run_dspbench_argv({"report", "--grid", kTiny, "--profile", "smoke", "--results", missing});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--results '" + missing + "': no such directory")) << r.out;
  EXPECT_FALSE(fs::exists(missing));
  r = run_dspbench_argv({"sweep", "--grid", kTiny, "--profile", "smoke", "--results", missing, "--collect"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_FALSE(fs::exists(missing));
}

// Item 10: a cell is one unit with its filter log. A damaged or deleted log stops a report before
// it writes anything (naming the log), and the next sweep recomputes the cell.
TEST(Hardening, ADamagedOrMissingFilterLogRecomputesItsCell) {
  const std::string dir = temp_dir("filter_log");
  const std::vector<std::string> sweep = {"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small",
                                          "--results", dir, "--jobs", "2", "--quiet"};
  CommandResult r = run_dspbench_argv(sweep);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(dir + "/cells"))
    if (e.path().string().size() > 11 && e.path().string().substr(e.path().string().size() - 11) == ".filter.csv")
      logs.push_back(e.path().string());  // not their .meta.json sidecars
  ASSERT_EQ(logs.size(), 2u);  // the DSP cell, two seeds
  const std::vector<std::string> report = {"report", "--grid", kTiny, "--profile", "smoke", "--results", dir, "--only", "curves"};

  for (const bool deleted : {false, true}) {
    const std::string text = read_file(logs[0]);
    if (deleted) fs::remove(logs[0]);
    else write_file_atomically(logs[0], text.substr(0, text.size() - 2) + "9\n");  // one value changed, same length
    const auto before = snapshot(dir);
    r = run_dspbench_argv(report);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, logs[0])) << r.out;
    EXPECT_TRUE(contains(r.out, deleted ? "is missing; rerun dspbench sweep to recompute the cell" : "is corrupt or changed")) << r.out;
    EXPECT_EQ(snapshot(dir), before) << "the report wrote files before it had checked its inputs";

    r = run_dspbench_argv(sweep);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "4 cells: 3 cached, 1 computed, 0 failed, 0 skipped, 1 corrupt files recomputed")) << r.out;
    file_format::read_sealed(logs[0], "filter_log");  // intact again
    r = run_dspbench_argv(report);
    EXPECT_EQ(r.exit_code, 3) << r.out;  // 3: curves also declares a dp cell this sweep (--only small) did not run
    EXPECT_TRUE(contains(r.out, "figure: " + dir + "/artefacts/curves.data.csv")) << r.out;
  }
}

// The filter diagnosis (dsp/filter_diagnosis.hpp) is part of a DSP cell's unit too: the row lists
// it in method_logs, and a cell whose diagnosis is gone is recomputed, to the same bytes.
TEST(Hardening, ADspCellsDiagnosisIsPartOfItsUnit) {
  const std::string dir = temp_dir("diagnosis");
  const std::vector<std::string> sweep = {"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small",
                                          "--results", dir, "--jobs", "2", "--quiet"};
  CommandResult r = run_dspbench_argv(sweep);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<std::string> diagnoses;
  for (const auto& e : fs::directory_iterator(dir + "/cells"))
    if (e.path().string().size() > 14 && e.path().string().substr(e.path().string().size() - 14) == ".diagnosis.csv")
      diagnoses.push_back(e.path().string());
  ASSERT_EQ(diagnoses.size(), 2u);  // the DSP cell, two seeds
  const std::string row_file = diagnoses[0].substr(0, diagnoses[0].size() - 14) + ".csv";
  EXPECT_TRUE(contains(read_file(row_file), ".diagnosis.csv=filter_diagnosis")) << read_file(row_file);
  const std::string text = file_format::read_sealed(diagnoses[0], "filter_diagnosis");
  EXPECT_EQ(text.rfind("step,section,key,value\n", 0), 0u) << text.substr(0, 80);
  EXPECT_TRUE(contains(text, ",summary,auroc,")) << text.substr(0, 200);
  fs::remove(diagnoses[0]);
  r = run_dspbench_argv(sweep);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "4 cells: 3 cached, 1 computed, 0 failed, 0 skipped, 1 corrupt files recomputed")) << r.out;
  EXPECT_EQ(file_format::read_sealed(diagnoses[0], "filter_diagnosis"), text);
}

// Item 11: --out is checked before any work, never replaces a file a dspbench run did not write
// (nor the run's own --dataset) unless --force, and a dead writer's temporary is cleaned up.
TEST(Hardening, OutIsCheckedBeforeTheWorkAndReplacesOnlyItsOwnKind) {
  const std::string dir = temp_dir("out");
  struct Case {
    std::string out, message;
  };
  for (const Case& c : std::vector<Case>{{"", "--out is empty: name the file to write"},
                                         {dir, "--out '" + dir + "' is a directory; name a file in it"},
                                         {dir + "/", "--out '" + dir + "/' names a directory; name a file in it"},
                                         {dir + "/none/x.csv", "cannot write into '" + dir + "/none': no such directory"}}) {
    const CommandResult r = run_dspbench_argv(train_bc(c.out));
    EXPECT_EQ(r.exit_code, 2) << c.out << "\n" << r.out;
    EXPECT_TRUE(contains(r.out, c.message)) << r.out;
    EXPECT_FALSE(contains(r.out, "success rate")) << "trained before refusing: " << r.out;
  }
  // A file of the user's: refused, then replaced with --force.
  write_file_atomically(dir + "/notes.csv", "my notes\n");
  CommandResult r = run_dspbench_argv(train_bc(dir + "/notes.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--out '" + dir + "/notes.csv' exists and is not a dspbench file; not replaced (--force "
                                                "replaces it)"))
      << r.out;
  EXPECT_EQ(read_file(dir + "/notes.csv"), "my notes\n");
  // The temporary of a writer killed with kill -9 goes on the next run.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  const std::string stale = dir + "/notes.csv.tmp." + host + "." + std::to_string(child) + ".00112233445566ff";
  write_file_atomically(stale, "half a row");
  r = run_dspbench_argv(with(train_bc(dir + "/notes.csv"), {"--force"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(first_row(file_format::read_sealed(dir + "/notes.csv", "results")).at("status"), "ok");
  EXPECT_FALSE(fs::exists(stale));
  // A dspbench file of another kind is not replaced either; the run's own input never is.
  r = run_dspbench_argv({"expert", "--task", "NeedleReach", "--episodes", "2", "--profile", "smoke", "--save",
                         dir + "/reach.dataset"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string dataset = read_file(dir + "/reach.dataset");
  r = run_dspbench_argv(train_bc(dir + "/reach.dataset"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "exists and is a dspbench dataset file, not results; not replaced")) << r.out;
  r = run_dspbench_argv(with(train_bc(dir + "/reach.dataset"), {"--dataset", dir + "/reach.dataset", "--force"}));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--out '" + dir + "/reach.dataset' is this run's input '" + dir + "/reach.dataset'")) << r.out;
  EXPECT_EQ(read_file(dir + "/reach.dataset"), dataset);
  r = run_dspbench_argv({"expert", "--task", "NeedleReach", "--episodes", "2", "--save", dir + "/notes.csv"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--save '" + dir + "/notes.csv' exists and is a dspbench results file, not dataset")) << r.out;
}

// Item 12 (the lock): a second sweep of the same shard on one directory is refused and told who
// is running.
TEST(Hardening, ASecondSweepOnOneDirectoryIsRefusedNamingTheHolder) {
  const std::string dir = temp_dir("lock");
  const DirectoryLock held(dir, ".dspbench.lock", "this test");
  const auto before = snapshot(dir);
  const CommandResult r =
      run_dspbench_argv({"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small", "--results", dir});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  EXPECT_TRUE(contains(r.out, "results directory '" + dir + "' is in use by pid " + std::to_string(::getpid()) + " on " +
                                  host))
      << r.out;
  EXPECT_TRUE(contains(r.out, "(this test)")) << r.out;
  EXPECT_EQ(snapshot(dir), before);
}

}  // namespace
}  // namespace dspbench
