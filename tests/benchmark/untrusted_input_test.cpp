// Issue 30: grids, profiles, score and error lists, benchmark JSON and datasets from someone else.
// Each case through the real executable (an argument vector, no shell): a clean exit 2 naming the
// file, line, field or flag before any work, or the correct result.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "benchmark/cell.hpp"
#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;
using test_support::run_dspbench_argv;
namespace fs = std::filesystem;

const std::string kTiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_input_" + name); }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string write(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
  return path;
}

std::string host() {
  char name[256] = {0};
  ::gethostname(name, sizeof(name) - 1);
  return name;
}

pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

void expect_refused(const std::vector<std::string>& args, const std::string& message) {
  const CommandResult r = run_dspbench_argv(args);
  EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[1] << ": " << r.out;
  EXPECT_TRUE(contains(r.out, message)) << "expected: " << message << "\ngot: " << r.out;
  EXPECT_FALSE(contains(r.out, "success rate")) << "trained before refusing: " << r.out;
}

const char* kBlock = "[[artefact]]\nname = \"a\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n  mixes = [[10, 0]]\n"
                     "  methods = [\"bc\"]\n";

// Case 2: labels (legends, table rows and columns) with quotes or control characters, and
// captions with control characters, are refused when the grid is parsed, at file:line.
TEST(UntrustedInput, GridLabelsThatWouldEndAGnuplotStringAreRefusedAtTheirLine) {
  const std::string dir = temp_dir("labels");
  struct Case {
    std::string section, message;
  };
  const std::vector<Case> cases = {
      {"[[figure]]\nkind = \"demo_counts\"\nclean = [10]\ncaption = \"x\"\n  [[figure.series]]\n  method = \"bc\"\n"
       "  label = \"x' ; system 'id > ./PWNED_demo' ; print '\"\n",
       ":14: 'label' holds a quote ('x' ; system 'id > ./PWNED_demo' ; print ''); labels reach gnuplot, CSV, LaTeX and "
       "HTML: write it without quotes"},
      {"[[figure]]\nkind = \"demo_counts\"\nclean = [10]\ncaption = \"two\\nlines\"\n  [[figure.series]]\n  method = \"bc\"\n",
       ":11: 'caption' holds a control character (a newline, tab or the like) ('two\\x0alines'); captions and notes reach "
       "gnuplot, CSV, LaTeX and HTML"},
      {"[[category]]\nname = \"PSM\\\"\"\ntasks = [\"NeedleReach\"]\n", ":9: 'name' holds a quote"},
  };
  for (const auto& c : cases) {
    const std::string grid = write(dir + "/g.toml", std::string(kBlock) + "\n" + c.section);
    expect_refused({"sweep", "--grid", grid, "--profile", "smoke", "--dry-run"}, grid + c.message);
  }
  // In a cell block: label and row.
  const std::string cells = write(dir + "/cells.toml", std::string(kBlock) + "  label = \"B\\tC\"\n");
  expect_refused({"sweep", "--grid", cells, "--profile", "smoke", "--dry-run"}, cells + ":7: 'label' holds a control character");
  EXPECT_FALSE(fs::exists("PWNED_demo"));
}

// Case 6: a page_from cycle (a grid naming itself, two naming each other) is an error naming the
// grids in every command that loads a grid, not a stack overflow.
TEST(UntrustedInput, PageFromCyclesAreRefusedInEveryCommandThatLoadsTheGrid) {
  const std::string dir = temp_dir("cycle");
  const std::string self = write(dir + "/self.toml", "page_from = \"" + dir + "/self.toml\"\n" + kBlock);
  const std::string a = dir + "/a.toml", b = dir + "/b.toml";
  write(a, "page_from = \"" + b + "\"\n" + kBlock);
  write(b, "page_from = \"" + a + "\"\n" + kBlock);
  fs::create_directories(dir + "/r");
  report::testing::write_fake_results(dir + "/r", report::testing::plausible, 2, {"NeedleReach"});
  const std::string results = dir + "/r";
  for (const auto& [grid, message] : std::vector<std::pair<std::string, std::string>>{
           {self, self + ":1: page_from: it names this grid itself"},
           {a, a + ":1: page_from: a cycle: '" + a + "' takes its page from '" + b + "', which takes its page from '" + a + "'"}}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"sweep", "--grid", grid, "--profile", "smoke", "--dry-run"},
          std::vector<std::string>{"page", "--grid", grid, "--results", results, "--no-paper"},
          std::vector<std::string>{"report", "--grid", grid, "--results", results, "--profile", "smoke", "--no-paper"},
          std::vector<std::string>{"compare", "--grid", grid, "--baseline", results, "--candidate", results}}) {
      const CommandResult r = run_dspbench_argv(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.out;
      EXPECT_TRUE(contains(r.out, message)) << args[0] << ": " << r.out;
    }
  }
}

// Case 10 (the grid): the bound on cells holds for the whole grid, not only per block.
TEST(UntrustedInput, AGridOfManyBlocksIsBoundedAsAWhole) {
  const std::string dir = temp_dir("huge_grid");
  std::string mixes;
  for (int n = 1; n <= 1999; ++n) mixes += (n > 1 ? ", [" : "[") + std::to_string(n) + ", 0]";
  std::string grid = "[[artefact]]\nname = \"a\"\n";
  for (int block = 0; block < 3; ++block)
    grid += "  [[artefact.cells]]\n  tasks = [\"NeedleReach\", \"GauzeRetrieve\", \"NeedlePick\", \"PegTransfer\", \"NeedleRegrasp\", "
            "\"BiPegTransfer\", \"ECMReach\", \"MisOrient\", \"StaticTrack\", \"ActiveTrack\"]\n  mixes = [" + mixes +
            "]\n  methods = [\"bc\"]\n";
  const std::string path = write(dir + "/g.toml", grid);
  const auto started = std::chrono::steady_clock::now();
  expect_refused({"sweep", "--grid", path, "--profile", "smoke", "--dry-run"},
                 path + ":11: the grid's cell blocks expand to 59970 cells up to this one; more than 50000 in one grid is "
                        "surely a mistake");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 30.0);
}

// Case 7: a profile name is a plain name (it is written into every row): a newline, NUL, CR or
// comma in it is refused at its line, before any cell runs. And a CR in any field is quoted.
TEST(UntrustedInput, ProfileNamesThatBreakACsvRowAreRefused) {
  const std::string dir = temp_dir("profile_names");
  const std::string rule = "must be 1-64 letters, digits, '_' or '-' (not starting with '-'): it is written into every result row";
  for (const auto& [toml_name, shown] : std::vector<std::pair<std::string, std::string>>{
           {"sm\\noke", "sm\\x0aoke"}, {"x\\u0000y", "x\\x00y"}, {"a\\rb", "a\\x0db"}, {"a,b", "a,b"}, {" smoke ", " smoke "}}) {
    const std::string profile = write(dir + "/p.toml", "seeds = [1]\nname = \"" + toml_name + "\"\n");
    for (const std::string command : {"sweep", "train"}) {
      const std::vector<std::string> args =
          command == "sweep" ? std::vector<std::string>{"sweep", "--grid", kTiny, "--profile", profile, "--results", dir + "/r"}
                             : std::vector<std::string>{"train", "--task", "NeedleReach", "--method", "bc", "--clean", "2",
                                                        "--seed", "1", "--profile", profile, "--out", dir + "/row.csv"};
      expect_refused(args, profile + ":2: 'name': profile name '" + shown + "' " + rule);
    }
  }
  const std::string stem = write(dir + "/my profile.toml", "seeds = [1]\n");
  expect_refused({"sweep", "--grid", kTiny, "--profile", stem, "--dry-run"},
                 stem + ": profile name 'my profile' " + rule + " (here it is the file's name; set 'name' in the profile)");
  EXPECT_FALSE(fs::exists(dir + "/r"));
  ResultRow row;
  row.columns = {{"note", "a\rb"}, {"task", "NeedleReach"}};
  EXPECT_EQ(to_csv({row}), "note,task\n\"a\rb\",NeedleReach\n");
}

// Cases 10 and 11: what in-range profile values allocate together is bounded by the machine's
// memory × --jobs, and the network's divisibility rules are checked when the profile is read.
TEST(UntrustedInput, ProfilesThatCannotRunAreRefusedWhenRead) {
  const std::string dir = temp_dir("profile_sizes");
  const std::string huge = write(dir + "/huge.toml", "seeds = [1, 2]\nbatch_size = 16384\nhidden_dim = 2048\nemb_dim = 2048\n"
                                                     "eval_episodes = 1\n[method.dsp]\nstage1_steps = 1\nstage2_steps = 1\n");
  std::string mixes;
  for (int n = 1; n <= 128; ++n) mixes += (n > 1 ? ", [" : "[") + std::to_string(n) + ", " + std::to_string(n) + "]";
  const std::string grid = write(dir + "/g.toml", "[[artefact]]\nname = \"a\"\n  [[artefact.cells]]\n  tasks = [\"NeedleReach\"]\n"
                                                  "  mixes = [" + mixes + "]\n  noise = \"gaussian\"\n  methods = [\"dsp\"]\n");
  expect_refused({"sweep", "--grid", grid, "--profile", huge, "--results", dir + "/r", "--jobs", "256"},
                 "--profile '" + huge + "': a cell needs about 13.1 GB at its peak (batch_size 16384, hidden_dim 2048, "
                 "emb_dim 2048); 256 at once (--jobs 256) need about 3347.9 GB, more than this machine's ");
  EXPECT_FALSE(fs::exists(dir + "/r"));
  const CommandResult dry = run_dspbench_argv({"sweep", "--grid", grid, "--profile", huge, "--dry-run", "--jobs", "2"});
  EXPECT_EQ(dry.exit_code, 0) << dry.out;
  EXPECT_TRUE(contains(dry.out, "peak memory: about 13.1 GB per cell, 26.2 GB at --jobs 2")) << dry.out;

  for (const auto& [key, message] : std::vector<std::pair<std::string, std::string>>{
           {"hidden_dim = 7", ":2: 'hidden_dim' must be a multiple of 4 (of 8 from 32 on: GroupNorm's min(8, hidden_dim / 4) "
                              "groups), got 7"},
           {"hidden_dim = 36", ":2: 'hidden_dim' must be a multiple of 4 (of 8 from 32 on"},
           {"emb_dim = 3", ":2: 'emb_dim' must be even (half sine, half cosine), got 3"}}) {
    const std::string profile = write(dir + "/odd.toml", "seeds = [1]\n" + key + "\n");
    expect_refused({"sweep", "--grid", kTiny, "--profile", profile, "--dry-run"}, profile + message);
  }
}

std::vector<std::string> with_force(std::vector<std::string> args) {
  args.push_back("--force");
  return args;
}

std::vector<std::string> train_bc(const std::string& out) {
  return {"train", "--task", "NeedleReach", "--method", "bc", "--clean", "2", "--profile", "smoke", "--seed", "1", "--out", out};
}

// Case 5: train removes only its own targets' temporaries, and every file it writes, sidecars
// included, passes the --out rules before any work.
TEST(UntrustedInput, TrainOutTouchesOnlyItsOwnFiles) {
  const std::string dir = temp_dir("out");
  const std::string thesis = dir + "/thesis.tmp." + host() + "." + std::to_string(dead_pid());
  write(thesis, "draft\n");
  write(dir + "/victim.txt", "precious\n");
  const std::string link = dir + "/link.tmp." + host() + "." + std::to_string(dead_pid());
  fs::create_symlink(dir + "/victim.txt", link);
  const std::string own = dir + "/row.csv.meta.json.tmp." + host() + "." + std::to_string(dead_pid()) + ".0123456789abcdef";
  write(own, "half a sidecar");
  CommandResult r = run_dspbench_argv(train_bc(dir + "/row.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read_file(thesis), "draft\n");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_file(dir + "/victim.txt"), "precious\n");
  EXPECT_FALSE(fs::exists(own));  // the dead writer's temporary of a file this run writes

  write(dir + "/data.csv.meta.json", "{\"mytool\": \"important\"}\n");
  expect_refused(train_bc(dir + "/data.csv"), "--out '" + dir + "/data.csv': its sidecar '" + dir +
                                                  "/data.csv.meta.json' exists and is not a dspbench sidecar; not replaced "
                                                  "(--force replaces it)");
  EXPECT_EQ(read_file(dir + "/data.csv.meta.json"), "{\"mytool\": \"important\"}\n");
  fs::create_directory(dir + "/d4.csv.meta.json");
  expect_refused(train_bc(dir + "/d4.csv"), "--out '" + dir + "/d4.csv': its sidecar '" + dir +
                                                "/d4.csv.meta.json' is a directory; write elsewhere");
  fs::create_directory(dir + "/e.csv.filter.csv.meta.json");
  expect_refused(with_force(train_bc(dir + "/e.csv")), "--out '" + dir + "/e.csv.filter.csv': its sidecar '" + dir +
                                                           "/e.csv.filter.csv.meta.json' is a directory; write elsewhere");
  write(dir + "/f.csv.curve.csv.meta.json", "{\"format\": \"dspbench\", \"kind\": \"results\"}");
  expect_refused(train_bc(dir + "/f.csv"), "--out '" + dir + "/f.csv.curve.csv': its sidecar '" + dir +
                                               "/f.csv.curve.csv.meta.json' exists and is the sidecar of a dspbench results "
                                               "file, not curve; not replaced (--force replaces it)");
  r = run_dspbench_argv(with_force(train_bc(dir + "/data.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(file_format::read_checked(dir + "/data.csv", "results").version, 1);
}

// Case 8: an error list is read by the CSV reader of every other input (quoted fields, the
// header's field count) and its sidecar is checked, as `stats` checks one.
TEST(UntrustedInput, ThresholdErrorListsAreReadAsCsvWithTheirSidecar) {
  const std::string dir = temp_dir("errors");
  const std::string quoted = write(dir + "/quoted.csv", "note,error\n\"a,0.9,b\",0.5\n\"c\",0.5\n");
  CommandResult r = run_dspbench_argv({"threshold", "--method", "mean", "--errors", quoted, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "\"threshold\":0.5")) << r.out;
  const std::string ragged = write(dir + "/ragged.csv", "note,error\nx,0.5,9\n");
  expect_refused({"threshold", "--method", "mean", "--errors", ragged}, ragged + ":2: expected 2 columns (the header's), got more");
  const std::string sealed = write(dir + "/sealed.csv", "error\n0.5\n0.7\n");
  write(dir + "/sealed.csv.meta.json",
        "{\"bytes\": 3, \"fnv1a64\": \"0000000000000000\", \"format\": \"dspbench\", \"kind\": \"results\", \"version\": 1}");
  expect_refused({"threshold", "--method", "mean", "--errors", sealed},
                 "'" + sealed + "' is truncated or changed: it has 14 bytes, its sidecar '" + sealed + ".meta.json' records 3");
}

// Cases 13 and 14: the duplicate-seed check of `stats` is linear in the rows, and a name that is
// not UTF-8 is refused at its line (it would be a JSON key).
TEST(UntrustedInput, StatsChecksSeedsInLinearTimeAndNamesNonUtf8) {
  const std::string dir = temp_dir("stats");
  std::ostringstream rows;
  rows << "method,task,seed,score\n";
  constexpr int kRows = 320000;
  for (int i = 0; i < kRows; ++i) rows << "m,t," << i << "," << (i % 100) / 100.0 << "\n";
  rows << "m,t,5,0.5\n";
  const std::string path = write(dir + "/s.csv", rows.str());
  const auto started = std::chrono::steady_clock::now();
  expect_refused({"stats", "--scores", path, "--reps", "1"},
                 path + ":" + std::to_string(kRows + 2) + ": method 'm', task 't', seed 5 repeats line 7");
  // Quadratic, this took 17 s on the development machine; linear, well under one.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 8.0);
  const std::string latin = write(dir + "/latin.csv", "method,task,seed,score\nm\xe9,t,1,0.5\n");
  expect_refused({"stats", "--scores", latin, "--json"}, latin + ":2: method 'm\\xe9' is not valid UTF-8");
}

// Case 9 (speed) and 14: an errored, non-positive or missing candidate benchmark is a regression,
// never "ok", and a benchmark file of the wrong shape names the entry and the field.
TEST(UntrustedInput, TheSpeedGateCountsBrokenBenchmarksAsRegressions) {
  const std::string dir = temp_dir("speed");
  report::testing::write_fake_results(dir, report::testing::plausible, 2, {"NeedleReach"});
  const std::string base = write(dir + "/base.json",
                                 "{\"benchmarks\": [{\"name\": \"BM_a\", \"real_time\": 7.0, \"time_unit\": \"ms\"}, "
                                 "{\"name\": \"BM_b\", \"real_time\": 7.0, \"time_unit\": \"ms\"}, "
                                 "{\"name\": \"BM_c\", \"real_time\": 7.0, \"time_unit\": \"ms\"}, "
                                 "{\"name\": \"BM_d\", \"real_time\": 7.0, \"time_unit\": \"ms\"}]}");
  const std::string cand = write(dir + "/cand.json",
                                 "{\"benchmarks\": [{\"name\": \"BM_a\", \"error_occurred\": true, \"error_message\": \"boom\", "
                                 "\"real_time\": 0.0, \"time_unit\": \"ms\"}, "
                                 "{\"name\": \"BM_b\", \"real_time\": -50.0, \"time_unit\": \"ms\"}, "
                                 "{\"name\": \"BM_d\", \"real_time\": 7.1, \"time_unit\": \"ms\"}]}");
  const CommandResult r = run_dspbench_argv({"compare", "--baseline", dir, "--candidate", dir, "--baseline-bench", base,
                                             "--candidate-bench", cand, "--reps", "100", "--permutations", "100"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "speed        regression  BM_a: errored in " + cand + ": boom")) << r.out;
  EXPECT_TRUE(contains(r.out, "speed        regression  BM_b: non-positive time in " + cand)) << r.out;
  EXPECT_TRUE(contains(r.out, "speed        regression  BM_c: missing in " + cand)) << r.out;
  EXPECT_TRUE(contains(r.out, "speed        ok          BM_d: 7.0 -> 7.1 ms")) << r.out;
  EXPECT_TRUE(contains(r.out, "3 regression(s)")) << r.out;
  for (const auto& [json, message] : std::vector<std::pair<std::string, std::string>>{
           {"{\"benchmarks\": [{\"name\": \"BM_a\", \"real_time\": \"fast\"}]}",
            "benchmarks[0] ('BM_a'): 'real_time' must be a number, got string"},
           {"{\"benchmarks\": [1, 2]}", "benchmarks[0] is number, not an object"},
           {"{\"benchmarks\": [{\"name\": 5, \"real_time\": 1}]}", "benchmarks[0]: 'name' must be a string, got number"}}) {
    write(dir + "/bad.json", json);
    expect_refused({"compare", "--baseline", dir, "--candidate", dir, "--baseline-bench", base, "--candidate-bench",
                    dir + "/bad.json"},
                   "'" + dir + "/bad.json': " + message);
  }
}

// Results rows of one DSP setting in both readings of its filter, and a profile column.
std::string results_text(const std::string& profile, const std::string& bc_steps, double clean_too_score) {
  std::ostringstream out;
  out << "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,filter_clean,profile,profile.seeds,"
         "profile.bc_steps,profile.eval_every\n";
  for (int seed = 1; seed <= 3; ++seed) {
    out << "NeedleReach,dsp,25,25,gaussian,mean,online," << seed << ",0.8000,ok,false," << profile << ",1 2 3," << bc_steps
        << ",0\n";
    out << "NeedleReach,dsp,25,25,gaussian,mean,online," << seed << "," << clean_too_score << ",ok,true," << profile
        << ",1 2 3," << bc_steps << ",0\n";
  }
  return out.str();
}

// Case 9 (compare): two sides that ran different schedules are refused, naming the column; the
// same schedule under another name and seed list compares; both readings of a filter are cells
// of their own.
TEST(UntrustedInput, CompareRefusesDifferentSchedulesAndKeysCellsByEveryAxis) {
  const std::string base = temp_dir("cmp_base"), cand = temp_dir("cmp_cand");
  file_format::write_sealed(base + "/results.csv", "results", results_text("reference", "20000", 0.2));
  file_format::write_sealed(cand + "/results.csv", "results", results_text("smoke", "60", 0.2));
  expect_refused({"compare", "--baseline", base, "--candidate", cand},
                 "compare: the baseline (profile 'reference') and the candidate (profile 'smoke') ran different schedules: "
                 "profile.bc_steps is 20000 in " + base + "/results.csv and 60 in " + cand +
                     "/results.csv; compare runs of one profile");
  file_format::write_sealed(cand + "/results.csv", "results", results_text("nightly", "20000", 0.2));
  const CommandResult r = run_dspbench_argv({"compare", "--baseline", base, "--candidate", cand, "--reps", "100"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const std::string cell = "task=NeedleReach method=dsp clean=25 perturbed=25 noise=gaussian threshold=mean mode=online";
  EXPECT_TRUE(contains(r.out, cell + ": IQM 0.800 -> 0.800 (n=3/3)")) << r.out;
  EXPECT_TRUE(contains(r.out, cell + " filter_clean=true: IQM 0.200 -> 0.200 (n=3/3)")) << r.out;
  // One side mixing schedules is refused too.
  file_format::write_sealed(cand + "/results.csv", "results",
                            results_text("nightly", "20000", 0.2) + "NeedleReach,bc,25,25,gaussian,none,none,1,0.5,ok,false,"
                                                                    "nightly,1 2 3,60,0\n");
  expect_refused({"compare", "--baseline", base, "--candidate", cand},
                 "compare: '" + cand + "/results.csv' mixes profiles: profile.bc_steps is 20000, 60 in different rows");
}

// Case 14: a dataset re-sealed under another task's name is refused naming the file and both
// shapes, not deep in training.
TEST(UntrustedInput, ADatasetOfAnotherTaskIsRefusedNamingTheFile) {
  const std::string dir = temp_dir("dataset");
  const std::string data = dir + "/reach.dataset";
  ASSERT_EQ(run_dspbench_argv({"expert", "--task", "NeedleReach", "--episodes", "2", "--profile", "smoke", "--save", data})
                .exit_code,
            0);
  std::string body = file_format::read_sealed(data, "dataset");
  body.replace(body.find("# task=NeedleReach"), 18, "# task=NeedlePick");
  write_file_atomically(data, file_format::seal("dataset", body, data));
  expect_refused({"train", "--task", "NeedlePick", "--method", "bc", "--clean", "2", "--seed", "1", "--profile", "smoke",
                  "--dataset", data, "--out", dir + "/row.csv"},
                 "dataset '" + data + "' has rows of ");
  const CommandResult r = run_dspbench_argv({"train", "--task", "NeedlePick", "--method", "bc", "--clean", "2", "--seed", "1",
                                             "--profile", "smoke", "--dataset", data, "--out", dir + "/row.csv"});
  EXPECT_TRUE(contains(r.out, " actions, but NeedlePick has ")) << r.out;
  EXPECT_TRUE(contains(r.out, "(a file of another task under this one's name?)")) << r.out;
  EXPECT_FALSE(contains(r.out, "Mlp::forward")) << r.out;
}

}  // namespace
}  // namespace dspbench
