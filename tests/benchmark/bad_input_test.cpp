// Bad input and faults, each through the real executable: a clear message naming the offender,
// a non-zero exit, no crash, and nothing half-written. Diverging runs are failed rows scored 0.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <map>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "envs/env.hpp"
#include "tests/benchmark/command.hpp"

namespace dspbench {
namespace {

using test_support::CommandResult;

CommandResult run(const std::string& args, const std::string& env = "") { return test_support::run_dspbench(args, env); }
// Fault injection (DSPBENCH_FAULT) exists only in the test build of the executable.
CommandResult run_hooks(const std::string& args, const std::string& env) {
  return test_support::run_dspbench(args, env, DSPBENCH_HOOKS_BINARY);
}

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_bad_" + name); }

// Every regular file under `dir`, recursively (temporaries included).
std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path().string());
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// Header and row of a `train --out` file as name → value.
std::map<std::string, std::string> row_of(const std::string& path) {
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  std::map<std::string, std::string> out;
  std::istringstream h(header), v(row);
  std::string name, value;
  while (std::getline(h, name, ',') && std::getline(v, value, ',')) out[name] = value;
  return out;
}

const std::string kProfile = " --profile smoke --seed 1";
const std::string kBc = "train --task NeedleReach --method bc --clean 2" + kProfile;
const std::string kBcNoProfile = "train --task NeedleReach --method bc --clean 2 --seed 1";

struct Case {
  std::string args, message;
};

// Runs each case; expects exit 2 (a dspbench::Error) or 1 ... (CLI11's usage errors), the
// message, and no file in `dir` afterwards.
void expect_rejected(const std::vector<Case>& cases, const std::string& dir) {
  for (const auto& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_GT(r.exit_code, 0) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n--- got:\n" << r.out;
    EXPECT_EQ(r.out.find("terminate called"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(joined(files_in(dir)), "") << c.args << " left files behind";
  }
}

TEST(BadInput, UnknownNamesSuggestTheNearest) {
  const std::string dir = temp_dir("names");
  const std::string out = " --out " + dir + "/x.csv";
  expect_rejected(
      {
          {"train --task NeedleRaech --method bc --clean 2" + kProfile + out,
           "unknown task 'NeedleRaech'; did you mean 'NeedleReach'?"},
          {"train --task NeedleReach --method dsq --clean 2" + kProfile + out, "unknown method 'dsq'; did you mean 'dsp'?"},
          {"train --task NeedleReach --method bc --clean 2 --perturbed 2 --noise gausian" + kProfile + out,
           "unknown noise 'gausian'; did you mean 'gaussian'?"},
          {"train --task NeedleReach --method dsp --clean 2 --threshold kmeanz" + kProfile + out,
           "unknown threshold 'kmeanz'; did you mean 'kmeans'?"},
          {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile smok" + out,
           "unknown profile 'smok'; did you mean 'smoke'?"},
          {"expert --task NeedlPick --episodes 2", "unknown task 'NeedlPick'; did you mean 'NeedlePick'?"},
          {"threshold --method otsuu --errors /dev/null", "unknown threshold 'otsuu'; did you mean 'otsu'?"},
          {"sweep --grid papr --profile smoke --results " + dir + "/r --dry-run", "unknown grid 'papr'; did you mean 'paper'?"},
          {"sweep --grid paper --only baseline --profile smoke --results " + dir + "/r --dry-run",
           "unknown artefact 'baseline'; did you mean 'baselines'?"},
      },
      dir);
}

TEST(BadInput, NegativeOrZeroCountsAreRefused) {
  const std::string dir = temp_dir("counts");
  const std::string out = " --out " + dir + "/x.csv";
  write_file_atomically(dir + "/zero.toml", "eval_episodes = 0\n");
  write_file_atomically(dir + "/neg.toml", "seeds = [1]\n[method.bc]\nsteps = -5\n");
  const std::string profiles = dir;  // the two profiles are inputs; nothing else may appear
  std::vector<Case> cases = {
      {"train --task NeedleReach --method bc --clean -3" + kProfile + out, "--clean must not be negative, got -3"},
      {"train --task NeedleReach --method bc --clean 2 --perturbed -1 --noise gaussian" + kProfile + out,
       "--perturbed must not be negative, got -1"},
      {"train --task NeedleReach --method bc --clean 0" + kProfile + out, "--clean and --perturbed are both 0"},
      {kBc + " --threads 0" + out, "--threads must be an integer in [1, 256], got 0"},
      {"expert --task NeedleReach --episodes 0", "--episodes must be positive, got 0"},
      {"expert --task NeedleReach --episodes -2", "--episodes must be positive, got -2"},
      {"sweep --grid paper --profile smoke --jobs 0 --results " + dir + "/r", "--jobs must be an integer in [1, 256], got 0"},
      {"sweep --grid paper --profile smoke --shard 0/2 --results " + dir + "/r --dry-run", "--shard I/N needs 1 <= I <= N"},
      {"stats --scores /dev/null --reps 0", "--reps must be an integer in [1, 10000000], got 0"},
      {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + dir + "/zero.toml" + out,
       dir + "/zero.toml:1: 'eval_episodes' must be an integer in [1, 10000], got 0"},
      {"train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + dir + "/neg.toml" + out,
       dir + "/neg.toml:3: [method.bc] 'steps' must be an integer in [1, 100000000], got -5"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_GT(r.exit_code, 0) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n--- got:\n" << r.out;
    EXPECT_EQ(files_in(dir).size(), 2u) << c.args << " left files behind:\n" << joined(files_in(dir));
  }
}

TEST(BadInput, MissingEmptyAndMalformedFilesAreNamed) {
  const std::string dir = temp_dir("files");
  const std::string in = temp_dir("files_in");
  write_file_atomically(in + "/empty.toml", "");
  write_file_atomically(in + "/blank.txt", "\n\n");
  write_file_atomically(in + "/empty.csv", "");
  write_file_atomically(in + "/bad_grid.toml",
                        "[[artefact]]\nname = \"x\"\n[[artefact.cells]]\nmethods = [\"bc\"]\ntasks = \"NeedleReach\nmixes = [[1, 0]]\n");
  write_file_atomically(in + "/typo_grid.toml",
                        "[[artefact]]\nname = \"x\"\n\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\nmixes = [[1, 0]]\n"
                        "methods = [\"dsp\"]\nthreshold = \"meen\"\n");
  write_file_atomically(in + "/mix_grid.toml",
                        "[[artefact]]\nname = \"x\"\n[[artefact.cells]]\ntasks = [\"NeedleReach\"]\n"
                        "mixes = [[1, \"a\"]]\nmethods = [\"bc\"]\n");
  write_file_atomically(in + "/dir_as_file.csv", "x");
  const std::string out = " --out " + dir + "/x.csv";
  const std::string results = " --results " + dir + "/r";
  expect_rejected(
      {
          {kBcNoProfile + " --profile " + in + "/missing.toml" + out, "cannot read profile '" + in + "/missing.toml': no such file"},
          {kBcNoProfile + " --profile " + in + "/empty.toml" + out, "'" + in + "/empty.toml' is empty"},
          {"sweep --grid " + in + "/missing.toml --profile smoke" + results, "cannot read grid '" + in + "/missing.toml'"},
          {"sweep --grid " + in + "/empty.toml --profile smoke" + results, "'" + in + "/empty.toml' is empty"},
          {"sweep --grid " + in + "/bad_grid.toml --profile smoke" + results, in + "/bad_grid.toml:5:"},
          {"sweep --grid " + in + "/typo_grid.toml --profile smoke" + results,
           in + "/typo_grid.toml:4: unknown threshold 'meen'; did you mean 'mean'?"},
          {"sweep --grid " + in + "/mix_grid.toml --profile smoke" + results,
           in + "/mix_grid.toml:5: each mix must be [N, Ñ] (two integers)"},
          {"threshold --method mean --errors " + in + "/missing.txt", "cannot open error list '" + in + "/missing.txt'"},
          {"threshold --method mean --errors " + in + "/blank.txt", "error list '" + in + "/blank.txt' is empty"},
          {"threshold --method mean --errors " + in, "cannot open error list '" + in + "'"},
          {"stats --scores " + in + "/missing.csv", "cannot read scores '" + in + "/missing.csv': no such file"},
          {"stats --scores " + in + "/empty.csv", "cannot read scores '" + in + "/empty.csv': the file is empty"},
          {"page --results " + in, "cannot read results '" + in + "/results.csv': no such file"},
          {"compare --baseline " + in + " --candidate " + in, "cannot read results '" + in + "/results.csv'"},
          {kBc + " --dataset " + in + "/missing.dataset" + out, "cannot read '" + in + "/missing.dataset': no such file"},
          {kBc + " --dataset " + in + "/empty.csv" + out, "'" + in + "/empty.csv' is empty (expected a dspbench dataset file)"},
          {kBc + " --dataset " + in + "/bad_grid.toml" + out, "has no dspbench header line"},
          {kBc + " --dataset " + in + out, "cannot read '" + in + "': it is a directory"},
      },
      dir);
}

TEST(BadInput, DatasetFilesAreVersionedAndHoldOnlySoManyEpisodes) {
  const std::string dir = temp_dir("dataset");
  const std::string data = dir + "/reach.dataset";
  const CommandResult saved =
      run("expert --task NeedleReach --episodes 3 --perturbed 2 --noise gaussian --seed 4 --save " + data);
  ASSERT_EQ(saved.exit_code, 0) << saved.out;
  EXPECT_NE(saved.out.find("3 clean episodes"), std::string::npos) << saved.out;
  EXPECT_EQ(read_file(data).rfind("# dspbench dataset v1 fnv1a64=", 0), 0u);

  // Training on the file gives the same row as generating the same episodes.
  const std::string cell = "train --task NeedleReach --method bc --clean 2 --perturbed 1 --noise gaussian --profile smoke --seed 4";
  ASSERT_EQ(run(cell + " --dataset " + data + " --out " + dir + "/from_file.csv").exit_code, 0);
  ASSERT_EQ(run(cell + " --out " + dir + "/generated.csv").exit_code, 0);
  const auto from_file = row_of(dir + "/from_file.csv"), generated = row_of(dir + "/generated.csv");
  for (const char* column : {"success_rate", "final_loss", "mean_return", "demo_clean_transitions",
                             "demo_perturbed_transitions", "demo_perturbed_labelled", "demo_clean_attempts",
                             "demo_perturbed_episode_success", "config_hash"})
    EXPECT_EQ(from_file.at(column), generated.at(column)) << column;
  // The row says where its demonstrations came from: the seed no longer reproduces them alone.
  EXPECT_EQ(generated.at("demo_source"), "generated");
  EXPECT_EQ(from_file.at("demo_source").rfind("dataset " + data + " fnv1a64=", 0), 0u) << from_file.at("demo_source");
  EXPECT_NE(from_file.at("demo_source").find(" seed=4 clean=2/3 perturbed=1/2"), std::string::npos);
  EXPECT_EQ(from_file.at("demo_non_finite_episodes"), "");  // counted for the whole file only

  const std::string out = " --out " + dir + "/x.csv";
  std::string text = read_file(data);
  write_file_atomically(dir + "/truncated.dataset", text.substr(0, text.size() - 100));
  std::string flipped = text;
  flipped[text.size() - 5] = flipped[text.size() - 5] == '1' ? '2' : '1';
  write_file_atomically(dir + "/flipped.dataset", flipped);
  std::string newer = text;
  newer.replace(newer.find(" v1 "), 4, " v9 ");
  write_file_atomically(dir + "/newer.dataset", newer);
  const std::string inputs = joined(files_in(dir));
  const std::vector<Case> cases = {
      {"train --task NeedleReach --method bc --clean 4 --profile smoke --seed 4 --dataset " + data + out,
       "--clean 4 asks more episodes than dataset '" + data + "' holds (3)"},
      {"train --task NeedleReach --method bc --clean 1 --perturbed 3 --noise gaussian --profile smoke --seed 4 --dataset " +
           data + out,
       "--perturbed 3 asks more episodes than dataset '" + data + "' holds (2)"},
      {"train --task NeedlePick --method bc --clean 1 --profile smoke --seed 4 --dataset " + data + out,
       "dataset '" + data + "' holds NeedleReach demonstrations, not NeedlePick"},
      {"train --task NeedleReach --method bc --clean 1 --perturbed 1 --noise uniform --profile smoke --seed 4 --dataset " +
           data + out,
       "dataset '" + data + "' has gaussian noise, --noise is uniform"},
      {"train --task NeedleReach --method bc --clean 1 --profile smoke --seed 4 --dataset " + dir + "/truncated.dataset" + out,
       "'" + dir + "/truncated.dataset' is truncated or corrupt"},
      {"train --task NeedleReach --method bc --clean 1 --profile smoke --seed 4 --dataset " + dir + "/flipped.dataset" + out,
       "'" + dir + "/flipped.dataset' is truncated or corrupt"},
      {"train --task NeedleReach --method bc --clean 1 --profile smoke --seed 4 --dataset " + dir + "/newer.dataset" + out,
       "dataset format v9, written by a newer dspbench; this build reads up to v1"},
      {"expert --task NeedleReach --episodes 2 --perturbed 1 --save " + dir + "/y.dataset", "--perturbed 1 needs --noise"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n--- got:\n" << r.out;
    EXPECT_EQ(joined(files_in(dir)), inputs) << c.args << " changed the directory";
  }
}

TEST(BadInput, DatasetFilesRefuseTheRecordedReadingOfActionNoise) {
  const std::string dir = temp_dir("dataset_reading");
  const std::string data = dir + "/reach.dataset", recorded = dir + "/recorded.toml";
  write_file_atomically(recorded, "seeds = [1]\naction_noise = \"recorded\"\n");
  const CommandResult save = run("expert --task NeedleReach --episodes 2 --profile " + recorded + " --save " + data);
  EXPECT_EQ(save.exit_code, 2) << save.out;
  EXPECT_NE(save.out.find("--save: profile 'recorded' has action_noise = 'recorded'; dataset files hold executed-noise "
                          "demonstrations only"),
            std::string::npos)
      << save.out;
  EXPECT_FALSE(file_exists(data));
  ASSERT_EQ(run("expert --task NeedleReach --episodes 2 --save " + data).exit_code, 0);
  const CommandResult train = run("train --task NeedleReach --method bc --clean 2 --seed 1 --profile " + recorded +
                                  " --dataset " + data + " --out " + dir + "/row.csv");
  EXPECT_EQ(train.exit_code, 2) << train.out;
  EXPECT_NE(train.out.find("--dataset: profile 'recorded' has action_noise = 'recorded'"), std::string::npos) << train.out;
  EXPECT_FALSE(file_exists(dir + "/row.csv"));
}

TEST(BadInput, CorruptOrNewerResultFilesAreNamed) {
  const std::string dir = temp_dir("corrupt");
  ASSERT_EQ(run(kBc + " --out " + dir + "/results.csv").exit_code, 0);
  const std::string good = read_file(dir + "/results.csv");
  const std::string side = dir + "/results.csv.meta.json";
  const std::string good_side = read_file(side);
  struct Damage {
    std::string text, sidecar, message;  // sidecar "": none
  };
  std::string newer = good_side, flipped = good;
  newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 2");
  flipped[flipped.size() - 3] = flipped[flipped.size() - 3] == '0' ? '1' : '0';
  std::string older_newer = file_format::seal("results", good, dir + "/results.csv");
  older_newer.replace(older_newer.find(" v1 "), 4, " v2 ");
  const std::vector<Damage> damages = {
      {good.substr(0, good.size() - 20), good_side, "is truncated or changed"},
      {flipped, good_side, "is corrupt or changed"},
      {good, "", "has no dspbench sidecar"},
      {"", good_side, "is empty"},
      {good, newer, "results format v2, written by a newer dspbench; this build reads up to v1"},
      {older_newer, "", "results format v2, written by a newer dspbench"},  // sealed in line, as before sidecars
  };
  for (const auto& d : damages) {
    write_file_atomically(dir + "/results.csv", d.text);
    if (d.sidecar.empty()) std::filesystem::remove(side);
    else write_file_atomically(side, d.sidecar);
    for (const std::string& args : {"page --results " + dir, "compare --baseline " + dir + " --candidate " + dir}) {
      const CommandResult r = run(args);
      EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
      EXPECT_NE(r.out.find("'" + dir + "/results.csv'"), std::string::npos) << r.out;
      EXPECT_NE(r.out.find(d.message), std::string::npos) << r.out;
    }
    EXPECT_FALSE(std::filesystem::exists(dir + "/report")) << "a report from a damaged file";
  }
}

TEST(BadInput, UnwritableResultsDirectoryFailsBeforeAnyWork) {
  const std::string dir = temp_dir("unwritable");
  write_file_atomically(dir + "/file", "x");
  const std::string tiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";
  // A path through a regular file (root can write anywhere else, so this holds for every user).
  CommandResult r = run(kBc + " --out " + dir + "/file/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot write into '" + dir + "/file': not a directory"), std::string::npos) << r.out;
  r = run(kBc + " --out " + dir + "/missing/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot write into '" + dir + "/missing': no such directory"), std::string::npos) << r.out;
  r = run("sweep --grid " + tiny + " --profile smoke --results " + dir + "/file/r");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(dir + "/file/r"), std::string::npos) << r.out;
  EXPECT_EQ(joined(files_in(dir)), dir + "/file\n");

  // A read-only file system (a read-only tmpfs mount when permitted; otherwise mode 0555, which
  // stops everyone but root).
  const std::string ro = dir + "/ro";
  std::filesystem::create_directories(ro);
  const bool mounted = ::mount("tmpfs", ro.c_str(), "tmpfs", MS_RDONLY, "size=64k") == 0;
  if (!mounted) {
    std::filesystem::permissions(ro, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    if (::geteuid() == 0) GTEST_SKIP() << "root without permission to mount: a read-only directory cannot be made";
  }
  r = run(kBc + " --out " + ro + "/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot write into '" + ro + "': Read-only file system"), std::string::npos) << r.out;
  r = run("sweep --grid " + tiny + " --profile smoke --results " + ro);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(ro), std::string::npos) << r.out;
  EXPECT_EQ(joined(files_in(ro)), "");
  if (mounted) ::umount(ro.c_str());
}

TEST(BadInput, FullDiskLeavesNoHalfWrittenFileAndNamesThePath) {
  const std::string dir = temp_dir("enospc");
  const std::string disk = dir + "/disk";
  std::filesystem::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=256k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (" << std::strerror(errno) << "); ENOSPC not exercised";
  struct Unmount {
    std::string path;
    ~Unmount() { ::umount(path.c_str()); }
  } unmount{disk};

  // 1. A write that runs out of space half way: the old file stays, no temporary is left.
  write_file_atomically(disk + "/old.csv", "old\n");
  const std::string big(1 << 20, 'x');
  try {
    write_file_atomically(disk + "/old.csv", big);
    ADD_FAILURE() << "1 MiB fitted into a 256 KiB tmpfs";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + disk + "/old.csv': No space left on device"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_file(disk + "/old.csv"), "old\n");
  EXPECT_EQ(joined(files_in(disk)), disk + "/old.csv\n");

  // 2. A full disk: the CLI fails before training, naming the directory, and writes nothing.
  {
    FILE* fill = std::fopen((disk + "/fill").c_str(), "wb");
    ASSERT_NE(fill, nullptr);
    while (std::fwrite(big.data(), 1, 4096, fill) == 4096) {
    }
    std::fclose(fill);
  }
  const std::string before = joined(files_in(disk));
  CommandResult r = run(kBc + " --out " + disk + "/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot write into '" + disk + "': No space left on device"), std::string::npos) << r.out;
  r = run("expert --task NeedleReach --episodes 1 --save " + disk + "/d.dataset");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("'" + disk + "': No space left on device"), std::string::npos) << r.out;
  const std::string tiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";
  r = run("sweep --grid " + tiny + " --profile smoke --results " + disk + "/r");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(disk + "/r"), std::string::npos) << r.out;
  EXPECT_EQ(joined(files_in(disk)), before);
}

TEST(Divergence, EveryNonFinitePathFailsItsCellWithTheStepAndCause) {
  const std::string dir = temp_dir("diverge");
  struct Fault {
    std::string site, method, failure;
  };
  const std::vector<Fault> faults = {
      {"bc.loss@3", "bc", "non-finite loss at training step 3"},
      {"bc.weights@5", "bc", "non-finite weights at training step 5"},
      {"dp.weights@4", "dp", "non-finite loss at training step 5"},  // NaN weights give a NaN loss at the next step
      {"dsp.actions@2", "dsp", "non-finite sampled actions in stage-2 scoring at training step 42"},  // 40 stage-1 steps
      {"eval.actions@7", "bc", "non-finite policy actions at evaluation step 7"},
  };
  for (const auto& f : faults) {
    const std::string out = dir + "/" + f.method + "_" + f.site + ".csv";
    const std::string extra = f.method == "bc" ? "" : " --perturbed 2 --noise gaussian";
    const CommandResult r = run_hooks("train --task NeedleReach --method " + f.method + " --clean 2" + extra + kProfile +
                                    " --out " + out,
                                "DSPBENCH_FAULT=" + f.site);
    EXPECT_EQ(r.exit_code, 3) << f.site << "\n" << r.out;  // 3: the row is written, and it is a failed run
    EXPECT_NE(r.out.find("(failed: " + f.failure.substr(0, 10)), std::string::npos) << r.out;
    const auto row = row_of(out);
    EXPECT_EQ(row.at("status"), "failed") << f.site;
    if (f.site == "dp.weights@4")  // NaN weights show as a NaN loss at the next step, or as NaN weights
      EXPECT_TRUE(row.at("failure") == f.failure || row.at("failure") == "non-finite weights at training step 5")
          << row.at("failure");
    else
      EXPECT_EQ(row.at("failure"), f.failure) << f.site;
    EXPECT_EQ(row.at("success_rate"), "0.0000") << f.site;
    EXPECT_EQ(row.at("successes"), "0") << f.site;
  }
  // Physics turning non-finite ends that episode as a failure, is logged, and the run goes on.
  const std::string out = dir + "/physics.csv";
  const CommandResult r = run_hooks(kBc + " --out " + out, "DSPBENCH_FAULT=eval.physics@10");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("evaluation episode 0: the physics state turned non-finite at step 10; the episode ends as a failure"),
            std::string::npos)
      << r.out;
  const auto row = row_of(out);
  EXPECT_EQ(row.at("status"), "ok");
  EXPECT_EQ(row.at("non_finite_episodes"), "1");
}

// A demonstration whose physics turns non-finite is logged and cut at that step: its rows before
// it are kept (perturbed) and nothing after it reaches the dataset.
TEST(Divergence, ADemonstrationWithNonFinitePhysicsIsCutAndCounted) {
  const std::string dir = temp_dir("demo_physics");
  const std::string args = "train --task NeedleReach --method bc --clean 2 --perturbed 2 --noise gaussian" + kProfile;
  const CommandResult r = run_hooks(args + " --out " + dir + "/cut.csv", "DSPBENCH_FAULT=demo.physics@10");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("NeedleReach perturbed demonstration 0: the physics state turned non-finite at step 10; the "
                       "episode is kept up to that step"),
            std::string::npos)
      << r.out;
  const auto cut = row_of(dir + "/cut.csv");
  EXPECT_EQ(cut.at("status"), "ok");
  EXPECT_EQ(cut.at("demo_non_finite_episodes"), "1");
  const CommandResult whole = run(args + " --out " + dir + "/whole.csv");
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  const auto full = row_of(dir + "/whole.csv");
  EXPECT_EQ(full.at("demo_non_finite_episodes"), "0");
  const int horizon = task_spec("NeedleReach").horizon;
  EXPECT_EQ(std::stoi(full.at("demo_perturbed_transitions")), 2 * horizon);
  EXPECT_EQ(std::stoi(cut.at("demo_perturbed_transitions")), horizon + 10);
}

TEST(Divergence, ASweepKeepsFailedCellsAsZerosAndTheReportSaysSo) {
  const std::string dir = temp_dir("diverge_sweep");
  const std::string tiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";
  const CommandResult r = run_hooks("sweep --grid " + tiny + " --profile smoke --results " + dir + " --jobs 2",
                                    "DSPBENCH_FAULT=bc.loss@2");
  EXPECT_EQ(r.exit_code, 4) << r.out;  // 4: some cells failed
  EXPECT_NE(r.out.find("diverged (kept as a result scored 0): non-finite loss at training step 2"), std::string::npos)
      << r.out;
  const std::string results = file_format::read_sealed(dir + "/results.csv", "results");
  EXPECT_NE(results.find(",failed,non-finite loss at training step 2,"), std::string::npos) << results;
  // The artefact counts both seeds of the BC cell as failed, and its IQM is 0 (not missing).
  const std::string artefact = file_format::read_sealed(dir + "/artefacts/small.csv", "artefact");
  EXPECT_NE(artefact.find(",BC,NeedleReach,3,3,gaussian,none,none,ok,2,2,0.0000,"), std::string::npos) << artefact;
  const CommandResult page = run("page --results " + dir + " --reps 200");
  ASSERT_EQ(page.exit_code, 0) << page.out;
  const std::string html = read_file(dir + "/report/report.html");
  EXPECT_NE(html.find("failed runs (scored 0)"), std::string::npos);
  EXPECT_EQ(html.find(" 0 failed runs (scored 0)"), std::string::npos) << "the failed runs are not counted";
}

}  // namespace
}  // namespace dspbench
