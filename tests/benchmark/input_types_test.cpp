// Issue 20, items 6, 7, 8 and 12: numbers and types from the command line and from TOML files,
// sizes that would allocate absurd memory, values that overflow double arithmetic and inputs
// that never end. Each case runs the real executable (or the parser it reaches) and checks the
// message: exit 2, the offender named, no abort, nothing written.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "tests/benchmark/command.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;

CommandResult run(const std::string& args) { return test_support::run_dspbench(args); }

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_types_" + name); }

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (!e.is_directory()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Case {
  std::string args, message;
};

// Exit status 2 (an error of ours, or any exception caught by main), the message, no abort, and
// `dir` unchanged.
void expect_error(const std::vector<Case>& cases, const std::string& dir) {
  const auto before = files_in(dir);
  for (const auto& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n--- expected:\n" << c.message << "\n--- got:\n" << r.out;
    EXPECT_EQ(r.out.find("terminate called"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(files_in(dir), before) << c.args << " changed " << dir;
  }
}

const std::string kTrain = "train --task NeedleReach --method bc --profile smoke";

// ---- item 6: sizes that used to end in std::bad_alloc / std::length_error (exit 134)

TEST(InputTypes, AbsurdSizesAreRefusedUpFrontWithTheirBound) {
  const std::string dir = temp_dir("sizes");
  write_file_atomically(dir + "/scores.csv", "method,task,seed,score\nbc,a,1,0.5\nbc,a,2,0.7\n");
  write_file_atomically(dir + "/wide.toml", "hidden_dim = 100000\n");
  write_file_atomically(dir + "/batch.toml", "seeds = [1]\nbatch_size = 2147483647\n");
  const std::string out = " --out " + dir + "/x.csv";
  expect_error(
      {
          {kTrain + " --clean 1 --perturbed 2147483647 --noise gaussian --seed 1" + out,
           "--perturbed must be at most 100000 episodes, got 2147483647"},
          {kTrain + " --clean 2147483647 --seed 1" + out, "--clean must be at most 100000 episodes, got 2147483647"},
          {"expert --task NeedleReach --episodes 2147483647", "--episodes must be at most 100000, got 2147483647"},
          {"expert --task NeedleReach --episodes 1 --threads 100000", "--threads must be an integer in [1, 256], got 100000"},
          {"stats --scores " + dir + "/scores.csv --reps -5", "--reps must be an integer in [1, 10000000], got '-5'"},
          {"stats --scores " + dir + "/scores.csv --reps 1000000000000000",
           "--reps must be an integer in [1, 10000000], got 1000000000000000"},
          {"stats --scores " + dir + "/scores.csv --reps 1e15", "--reps must be an integer in [1, 10000000], got '1e15'"},
          {"compare --baseline " + dir + " --candidate " + dir + " --reps -1",
           "--reps must be an integer in [1, 10000000], got '-1'"},
          {"page --results " + dir + " --reps -1", "--reps must be an integer in [1, 10000000], got -1"},
          {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + dir + "/wide.toml" + out,
           dir + "/wide.toml:1: 'hidden_dim' must be an integer in [1, 2048], got 100000"},
          {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + dir + "/batch.toml" + out,
           dir + "/batch.toml:2: 'batch_size' must be an integer in [1, 16384], got 2147483647"},
          {"sweep --grid paper --profile " + dir + "/wide.toml --results " + dir + " --dry-run",
           dir + "/wide.toml:1: 'hidden_dim' must be an integer in [1, 2048], got 100000"},
      },
      dir);
}

// Whatever escapes a subcommand is a message and exit 2 from main's one handler. A string where a
// benchmark time belongs used to reach it as nlohmann's type_error ("type must be number, but is
// string"); since issue 30 (case 14) the reader names the file, the benchmark and the field.
TEST(InputTypes, AnyExceptionIsAMessageAndExitStatusTwo) {
  const std::string dir = temp_dir("handler");
  ASSERT_EQ(run(kTrain + " --clean 2 --seed 1 --out " + dir + "/results.csv").exit_code, 0);
  write_file_atomically(dir + "/micro.json", "{\"benchmarks\": [{\"name\": \"BM_X\", \"real_time\": \"fast\"}]}\n");
  expect_error({{"compare --baseline " + dir + " --candidate " + dir + " --reps 100",
                 "dspbench: error: '" + dir + "/micro.json': benchmarks[0] ('BM_X'): 'real_time' must be a number, got string"}},
               dir);
  const CommandResult r = run("compare --baseline " + dir + " --candidate " + dir + " --reps 100");
  EXPECT_EQ(r.out.find("nlohmann"), std::string::npos) << r.out;
}

// ---- item 7: seeds are exactly what was typed, or an error

TEST(InputTypes, SeedsOutsideTheirTypeAreErrors) {
  const std::string dir = temp_dir("seeds");
  const std::string out = " --out " + dir + "/x.csv";
  const std::string range = "--seed must be an integer in [0, 18446744073709551615], got ";
  expect_error(
      {
          {kTrain + " --clean 2 --seed -1" + out, range + "'-1'"},
          {kTrain + " --clean 2 --seed 18446744073709551616" + out, range + "'18446744073709551616' (out of range)"},
          {kTrain + " --clean 2 --seed 99999999999999999999999" + out, range + "'99999999999999999999999' (out of range)"},
          {kTrain + " --clean 2 --seed 12abc" + out, range + "'12abc'"},
          {kTrain + " --clean 2 --seed 0x10" + out, range + "'0x10'"},
          {kTrain + " --clean 2 --seed ''" + out, range + "''"},
          {kTrain + " --clean 2x --seed 1" + out, "--clean must be an integer in [-2147483648, 2147483647], got '2x'"},
          {kTrain + " --clean 4294967298 --seed 1" + out,
           "--clean must be an integer in [-2147483648, 2147483647], got '4294967298' (out of range)"},
          {"expert --task NeedleReach --episodes 1 --seed -1", range + "'-1'"},
          {"stats --scores /dev/null --seed -1", range + "'-1'"},
          {"page --results " + dir + " --seed 18446744073709551616", range + "'18446744073709551616' (out of range)"},
          {kTrain + " --clean 2 --seed 1 --filter-clean 5" + out, "--filter-clean must be true or false, got '5'"},
          {kTrain + " --clean 2 --seed 1 --filter-clean yes" + out, "--filter-clean must be true or false, got 'yes'"},
          {"stats --scores /dev/null --confidence nan", "--confidence must be a finite number in [0, 1], got 'nan'"},
          {"compare --baseline " + dir + " --candidate " + dir + " --margin inf",
           "--margin must be a finite number in [0, 1], got 'inf'"},
      },
      dir);
  // The largest seed is accepted as itself, and a leading zero is decimal, not octal.
  CommandResult r = run("expert --task NeedleReach --episodes 1 --seed 18446744073709551615 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"seed\":18446744073709551615"), std::string::npos) << r.out;
  r = run("expert --task NeedleReach --episodes 1 --seed 010 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"seed\":10"), std::string::npos) << r.out;
}

// ---- item 8: a TOML value of the wrong type, a repeated seed, an unknown name where unused

std::string grid_error(const std::string& block) {
  return testing::error_text([&] {
    parse_grid("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\n" + block, "g.toml");
  });
}

TEST(InputTypes, GridValuesOfTheWrongTypeNameTheFileKeyAndLine) {
  EXPECT_EQ(grid_error("mixes = [[4, 0]]\nmethods = [\"bc\"]\nfilter_clean = \"no\"\n"),
            "g.toml:7: 'filter_clean' must be true or false, got a string");
  EXPECT_EQ(grid_error("mixes = [[4, 0]]\nmethods = [\"bc\"]\nlabel = 3\n"), "g.toml:7: 'label' must be a string, got an integer");
  EXPECT_EQ(grid_error("mixes = [[4, 0]]\nmethods = [\"bc\"]\npaper = true\n"),
            "g.toml:7: 'paper' must be a string, got a boolean");
  EXPECT_EQ(grid_error("mixes = [[4, 0]]\nmethods = \"bc\"\n"), "(no error)");  // one string is a list of one
  EXPECT_EQ(testing::error_text([] { parse_grid("[[artefact]]\nname = 5\n", "g.toml"); }),
            "g.toml:2: 'name' must be a string, got an integer");
  EXPECT_EQ(testing::error_text([] { parse_grid("[[artefact]]\nname = \"a\"\nkind = 1\n", "g.toml"); }),
            "g.toml:3: 'kind' must be a string, got an integer");
  const Grid g = parse_grid("[[artefact]]\nname = \"a\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\n"
                            "mixes = [[4, 0]]\nmethods = [\"bc\"]\nfilter_clean = false\n",
                            "g.toml");
  EXPECT_FALSE(g.artefacts.at(0).cells.at(0).config.filter_clean);
}

TEST(InputTypes, UnknownNamesAreErrorsWhereACellDoesNotUseThem) {
  auto starts_with = [](const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; };
  EXPECT_PRED2(starts_with, grid_error("mixes = [[4, 0]]\nmethods = [\"bc\"]\nnoise = [\"gausian\"]\n"),
               "g.toml:3: unknown noise 'gausian'; did you mean 'gaussian'?");
  EXPECT_PRED2(starts_with,
               grid_error("mixes = [[4, 2]]\nmethods = [\"bc\"]\nnoise = [\"gaussian\"]\nmode = [\"ofline\"]\n"),
               "g.toml:3: unknown mode 'ofline'; did you mean");
  EXPECT_PRED2(starts_with, grid_error("mixes = [[4, 0]]\nmethods = [\"bc\"]\nthreshold = [\"meen\"]\n"),
               "g.toml:3: unknown threshold 'meen'; did you mean 'mean'?");
  const std::string dir = temp_dir("names");
  const std::string out = " --out " + dir + "/x.csv";
  expect_error(
      {
          {kTrain + " --clean 2 --seed 1 --noise gausian" + out, "unknown noise 'gausian'; did you mean 'gaussian'?"},
          {kTrain + " --clean 2 --seed 1 --mode ofline" + out, "unknown mode 'ofline' (known: online, offline)"},
          {kTrain + " --clean 2 --seed 1 --threshold meen" + out, "unknown threshold 'meen'; did you mean 'mean'?"},
          {"expert --task NeedleReach --episodes 1 --noise gausian --save " + dir + "/y.dataset",
           "unknown noise 'gausian'; did you mean 'gaussian'?"},
      },
      dir);
}

TEST(InputTypes, ProfileTypesAndRepeatedSeedsThroughTheCli) {
  const std::string dir = temp_dir("profile_types");
  write_file_atomically(dir + "/seeds.toml", "eval_episodes = 2\nseeds = 3\n");
  write_file_atomically(dir + "/schedule.toml", "schedule = 5\n");
  write_file_atomically(dir + "/twice.toml", "seeds = [1, 1]\n");
  const std::string out = " --out " + dir + "/x.csv";
  const std::string train = "train --task NeedleReach --method bc --clean 2 --seed 1 --profile ";
  const std::string sweep = "sweep --grid paper --only needle_reach --dry-run --results " + dir + " --profile ";
  expect_error(
      {
          {train + dir + "/seeds.toml" + out, dir + "/seeds.toml:2: 'seeds' must be a list of integers such as [1, 2, 3], got an integer"},
          {train + dir + "/schedule.toml" + out, dir + "/schedule.toml:1: 'schedule' must be a string, got an integer"},
          {sweep + dir + "/twice.toml", dir + "/twice.toml:1: seed 1 is listed twice in 'seeds'"},
      },
      dir);
}

// ---- item 12: overflow to inf/nan, and inputs that never end

TEST(InputTypes, ValuesNearTheDoubleLimitGiveAnErrorOrAFiniteResult) {
  const std::string dir = temp_dir("huge");
  write_file_atomically(dir + "/errors.txt", "1e308\n1.5e308\n1.7e308\n");
  write_file_atomically(dir + "/scores.csv", "method,task,seed,score\nbc,a,1,1e308\nbc,a,2,1.7e308\nbc,a,3,1.6e308\nbc,a,4,1.5e308\n");
  expect_error(
      {
          {"threshold --method mean --errors " + dir + "/errors.txt",
           "the mean threshold of '" + dir + "/errors.txt' overflows double precision"},
          {"threshold --method loose --errors " + dir + "/errors.txt", "the loose threshold of '" + dir + "/errors.txt'"},
          {"threshold --method strict --errors " + dir + "/errors.txt --json", "the strict threshold of '" + dir + "/errors.txt'"},
          {"stats --scores " + dir + "/scores.csv --reps 100",
           "'" + dir + "/scores.csv': the IQM of method 'bc' overflows double precision"},
          {"stats --scores " + dir + "/scores.csv --reps 100 --json", "the IQM of method 'bc' overflows"},
      },
      dir);
  // The thresholds computed in log space stay finite, and print as numbers.
  for (const std::string method : {"otsu", "kmeans"}) {
    const CommandResult r = run("threshold --method " + method + " --errors " + dir + "/errors.txt");
    EXPECT_EQ(r.exit_code, 0) << method << "\n" << r.out;
    EXPECT_EQ(r.out.find("inf"), std::string::npos) << method << "\n" << r.out;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << method << "\n" << r.out;
  }
}

TEST(InputTypes, DevicesFifosAndFilesWithoutNewlinesAreRefusedWithoutHanging) {
  const std::string dir = temp_dir("devices");
  ASSERT_EQ(::mkfifo((dir + "/fifo.toml").c_str(), 0600), 0);
  write_file_atomically(dir + "/one_line.dataset", std::string(1 << 20, 'x'));
  write_file_atomically(dir + "/header_only.dataset", "# dspbench dataset v1 fnv1a64=0000000000000000");
  const std::string out = " --out " + dir + "/x.csv";
  const std::string fifo = dir + "/fifo.toml";
  expect_error(
      {
          {kTrain + " --clean 2 --seed 1 --dataset /dev/zero" + out, "cannot read '/dev/zero': not a regular file"},
          {kTrain + " --clean 2 --seed 1 --dataset " + fifo + out, "cannot read '" + fifo + "': not a regular file"},
          {kTrain + " --clean 2 --seed 1 --dataset " + dir + "/one_line.dataset" + out, "has no dspbench header line"},
          {kTrain + " --clean 2 --seed 1 --dataset " + dir + "/header_only.dataset" + out, dir + "/header_only.dataset"},
          {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + fifo + out,
           "cannot read profile '" + fifo + "': not a regular file"},
          {"sweep --grid " + fifo + " --profile smoke --dry-run --results " + dir,
           "cannot read grid '" + fifo + "': not a regular file"},
          {"threshold --method mean --errors /dev/zero", "cannot open error list '/dev/zero' (missing or not a regular file)"},
          {"threshold --method mean --errors " + fifo, "cannot open error list '" + fifo + "' (missing or not a regular file)"},
          {"stats --scores /dev/zero", "cannot read scores '/dev/zero': not a regular file"},
          {"stats --scores " + fifo, "cannot read scores '" + fifo + "': not a regular file"},
      },
      dir);
}

}  // namespace
}  // namespace dspbench
