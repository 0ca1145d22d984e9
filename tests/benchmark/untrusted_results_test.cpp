// Issue 30: a results directory is someone else's (a cluster's shared directory, a colleague's
// tarball, a CI artefact), so what its results.csv, cells/ and report/ hold is hostile input.
// Each case runs the real executable with an argument vector (no shell) and checks the message,
// that nothing ran, and that nothing was written outside the results directory. The sidecars are
// re-sealed after each edit, as anyone can (FNV-1a is integrity, not authentication).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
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
namespace fs = std::filesystem;

const std::string kTiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";

std::string temp_dir(const std::string& name) { return test_support::fresh_temp_dir("dspbench_untrusted_" + name); }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Every regular file under `dir` with its contents.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out[e.path().string()] = read_file(e.path().string());
  return out;
}

// Replaces the first `from` by `to` in a sealed CSV and writes its sidecar anew.
void reseal(const std::string& path, const std::string& kind, const std::string& from, const std::string& to) {
  std::string body = file_format::read_sealed(path, kind);
  const size_t at = body.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  body.replace(at, from.size(), to);
  file_format::write_sealed(path, kind, body);
}

// A fake results directory the page reads (rows as the harness writes them).
std::string fake_results(const std::string& name) {
  const std::string dir = temp_dir(name);
  report::testing::write_fake_results(dir, report::testing::plausible, 2, {"NeedleReach"});
  return dir;
}

bool no_file_named(const std::string& root, const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(root, ec))
    if (e.path().filename() == name) return false;
  return !fs::exists(name);
}

// Cases 1 and 3: a task (or another name) that would end a gnuplot string, or climb out of the
// directory, is refused where results.csv is read, by every command that reads it, before
// anything is written; so is a name the registries do not know.
TEST(UntrustedResults, NamesInResultsThatAreNotRegisteredAreRefusedBeforeAnyWork) {
  const std::string root = temp_dir("names");
  struct Case {
    std::string column_from, column_to, message;
  };
  const std::string rule = "is not a name dspbench writes (1-64 letters, digits, '_' or '-' (not starting with '-'))";
  const std::vector<Case> cases = {
      {"\nNeedleReach,", "\n\"x' ; system 'touch PWNED' ; print 'y\",", "task 'x' ; system 'touch PWNED' ; print 'y' " + rule},
      {"\nNeedleReach,", "\nx/../../../outside/evil,", "task 'x/../../../outside/evil' " + rule},
      {"\nNeedleReach,", "\nNeedleRaech,", "unknown task 'NeedleRaech'; did you mean 'NeedleReach'?"},
      {"\nNeedleReach,bc,", "\nNeedleReach,b'c,", "method 'b'c' " + rule},
      {",ok,20,", ",fine,20,", "unknown status 'fine'"},
  };
  for (const auto& c : cases) {
    const std::string dir = fake_results("names_dir");
    reseal(dir + "/results.csv", "results", c.column_from, c.column_to);
    const auto before = snapshot(dir);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"page", "--results", dir, "--no-paper", "--reps", "100"},
          std::vector<std::string>{"report", "--results", dir, "--profile", "smoke", "--grid", kTiny, "--no-paper"},
          std::vector<std::string>{"compare", "--baseline", dir, "--candidate", dir, "--reps", "100"}}) {
      const CommandResult r = run_dspbench_argv(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.out;
      EXPECT_TRUE(contains(r.out, dir + "/results.csv:2: " + c.message)) << args[0] << ": " << r.out;
    }
    EXPECT_EQ(snapshot(dir), before) << "a command wrote files before it had checked its input";
    EXPECT_TRUE(no_file_named(root, "PWNED"));
    EXPECT_FALSE(fs::exists(fs::path(dir).parent_path() / "outside"));
  }
}

// Case 1 through cells/: a planted cell under a real key, its task a gnuplot injection (or another
// task), is not this cell's row; --collect leaves it out, and a sweep recomputes it.
TEST(UntrustedResults, APlantedCellIsNeverMergedIntoResults) {
  const std::string dir = temp_dir("cell");
  const std::vector<std::string> sweep = {"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small",
                                          "--results", dir, "--no-paper", "--quiet"};
  ASSERT_EQ(run_dspbench_argv(sweep).exit_code, 0);
  std::vector<std::string> bc_cells;
  for (const auto& e : fs::directory_iterator(dir + "/cells")) {
    const std::string path = e.path().string();
    if (path.size() > 4 && path.substr(path.size() - 4) == ".csv" && path.find(".filter.") == std::string::npos &&
        path.find(".diagnosis.") == std::string::npos && contains(file_format::read_sealed(path, "cell"), ",bc,"))
      bc_cells.push_back(path);
  }
  ASSERT_EQ(bc_cells.size(), 2u);
  reseal(bc_cells[0], "cell", "\nNeedleReach,", "\n\"x' ; system 'touch PWNED' ; print 'y\",");
  reseal(bc_cells[1], "cell", "\nNeedleReach,", "\nNeedlePick,");  // a valid task, but not the key's

  CommandResult r = run_dspbench_argv({"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small", "--results", dir,
                                       "--no-paper", "--collect"});
  EXPECT_EQ(r.exit_code, 3) << r.out;  // two cells missing
  EXPECT_TRUE(contains(r.out, "4 cells: 2 cached, 0 computed, 0 failed, 0 skipped, 2 corrupt files not collected, 2 missing"))
      << r.out;
  EXPECT_TRUE(contains(r.out, bc_cells[0] + " (or its filter log) is partial, corrupt, missing or not this cell's row; "
                                            "not collected (--collect computes nothing)"))
      << r.out;
  const std::string results = file_format::read_sealed(dir + "/results.csv", "results");
  EXPECT_FALSE(contains(results, "PWNED")) << results;
  EXPECT_FALSE(contains(results, "NeedlePick")) << results;
  EXPECT_TRUE(no_file_named(dir, "PWNED"));

  r = run_dspbench_argv(sweep);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "2 cached, 2 computed, 0 failed, 0 skipped, 2 corrupt files recomputed")) << r.out;
  EXPECT_TRUE(no_file_named(dir, "PWNED"));
}

// Case 4: gnuplot opens its outputs itself; a symlink planted at any figure file is replaced, and
// its target left alone.
TEST(UntrustedResults, SymlinksPlantedAtFigureFilesAreReplacedNotFollowed) {
  const std::string dir = fake_results("links");
  const std::string victims = temp_dir("links_victims");
  fs::create_directories(dir + "/report/figures");
  const std::vector<std::string> suffixes = {".png", ".pdf", ".dat", ".gp", ".log"};
  for (const auto& suffix : suffixes) {
    write_file_atomically(victims + "/victim" + suffix, "precious\n");
    fs::create_symlink(victims + "/victim" + suffix, dir + "/report/figures/demo_counts" + suffix);
  }
  const CommandResult r = run_dspbench_argv({"page", "--results", dir, "--no-paper", "--reps", "100"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& suffix : suffixes) EXPECT_EQ(read_file(victims + "/victim" + suffix), "precious\n") << suffix;
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "no gnuplot here: the figures are not drawn";
  for (const auto& suffix : suffixes) {
    const std::string path = dir + "/report/figures/demo_counts" + suffix;
    EXPECT_FALSE(fs::is_symlink(path)) << path;
    if (suffix != ".log") {  // gnuplot logs nothing when it succeeds
      EXPECT_GT(fs::file_size(path), 0u) << path;
    }
  }
  EXPECT_TRUE(contains(r.out, "wrote: " + dir + "/report/figures/demo_counts.png")) << r.out;
  for (const auto& e : fs::directory_iterator(dir + "/report/figures")) {  // no scratch directory left
    EXPECT_FALSE(e.is_directory()) << e.path();
  }
}

// The pids of `parent`'s children running `program` (from /proc).
std::vector<pid_t> children_named(pid_t parent, const std::string& program) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && line.substr(open + 1, close - open - 1) == program && state != 'Z') out.push_back(std::stoi(name));
  }
  return out;
}

bool running(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const size_t close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

// Case 4 (Ctrl-C, SIGTERM): gnuplot ends with dspbench, and an interrupted page leaves every
// figure the previous page shows whole (never a 0-byte PNG).
TEST(UntrustedResults, GnuplotEndsWithAnInterruptedPageAndNoFigureIsLeftHalfWritten) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "no gnuplot here";
  const std::string dir = fake_results("signal");
  const std::vector<std::string> page = {"page", "--results", dir, "--no-paper", "--reps", "200"};
  ASSERT_EQ(run_dspbench_argv(page).exit_code, 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv = {const_cast<char*>(DSPBENCH_BINARY)};
    for (const auto& a : page) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(DSPBENCH_BINARY, argv.data());
    ::_exit(127);
  }
  std::vector<pid_t> gnuplot;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (gnuplot.empty() && std::chrono::steady_clock::now() < deadline) {
    gnuplot = children_named(pid, "gnuplot");
    if (gnuplot.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(gnuplot.empty()) << "the page started no gnuplot";
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  const auto figures_now = snapshot(dir + "/report/figures");
  bool gone = false;
  for (int i = 0; i < 500 && !gone; ++i) {
    gone = !running(gnuplot.front());
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone) << "gnuplot " << gnuplot.front() << " still runs after dspbench ended";
  // Nothing writes into the figures once dspbench has gone.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_TRUE(snapshot(dir + "/report/figures") == figures_now) << "a figure changed after dspbench had ended";
  // Every figure the page (the previous, complete one) shows is there and whole.
  const std::string html = read_file(dir + "/report/report.html");
  int shown = 0;
  for (size_t at = html.find("src=\"figures/"); at != std::string::npos; at = html.find("src=\"figures/", at + 1)) {
    const size_t end = html.find('"', at + 5);
    const std::string png = dir + "/report/" + html.substr(at + 5, end - at - 5);
    EXPECT_TRUE(file_exists(png)) << png;
    EXPECT_GT(fs::file_size(png), 100u) << png;
    ++shown;
  }
  EXPECT_GT(shown, 3);
  for (const auto& e : fs::directory_iterator(dir + "/report/figures")) {
    if (e.is_regular_file() && e.path().extension() == ".png") {
      EXPECT_GT(e.file_size(), 0u) << e.path();
    }
  }
  // The next page removes the killed one's scratch directory.
  ASSERT_EQ(run_dspbench_argv(page).exit_code, 0);
  for (const auto& e : fs::directory_iterator(dir + "/report/figures")) {
    EXPECT_FALSE(e.is_directory()) << e.path();
  }
}

// Case 12: one lock per results directory for every shard specification. Here the test holds
// what a running sweep would; each refused sweep names the holder and computes nothing.
TEST(UntrustedResults, OverlappingShardSpecificationsAreRefusedAndShardsOfOneCountShare) {
  const std::string dir = temp_dir("shards");
  auto sweep = [&](const std::string& shard) {
    return run_dspbench_argv({"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small", "--results", dir,
                              "--no-paper", "--quiet", "--shard", shard});
  };
  using Mode = DirectoryLock::Mode;
  {
    const DirectoryLock shard(dir, ".dspbench.lock", "a shard 1/2", Mode::shared);  // a shard runs
    const CommandResult r = sweep("1/1");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "results directory '" + dir + "' is in use by pid " + std::to_string(::getpid())))
        << r.out;
    EXPECT_TRUE(contains(r.out, "(a shard 1/2) (lock " + dir + "/.dspbench.lock)")) << r.out;
  }
  {
    const DirectoryLock full(dir, ".dspbench.lock", "a full sweep");
    const CommandResult r = sweep("2/2");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "(a full sweep) (lock " + dir + "/.dspbench.lock)")) << r.out;
  }
  {
    const DirectoryLock shared(dir, ".dspbench.lock", "a shard 1/2", Mode::shared);
    const DirectoryLock count(dir, ".dspbench.lock.shards-of-2", "a shard 1/2", Mode::shared);
    const DirectoryLock one(dir, ".dspbench.lock.shard-1-of-2", "a shard 1/2");
    CommandResult r = sweep("1/3");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "with another shard count (2, lock " + dir +
                                    "/.dspbench.lock.shards-of-2); shards of one directory must all be I/3 or all I/2"))
        << r.out;
    r = sweep("1/2");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "(lock " + dir + "/.dspbench.lock.shard-1-of-2)")) << r.out;
    EXPECT_FALSE(fs::exists(dir + "/results.csv"));
    r = sweep("2/2");  // the other shard of the same count runs beside it
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "2 cells: 0 cached, 2 computed, 0 failed")) << r.out;
  }
}

// Case 12: every directory a sweep writes into is probed before the first cell trains.
TEST(UntrustedResults, UnwritableCellsOrReportDirectoriesStopASweepBeforeWork) {
  for (const std::string sub : {"cells", "report"}) {
    const std::string dir = temp_dir("probe_" + sub);
    fs::create_symlink("/proc/self", dir + "/" + sub);  // a directory nobody can create files in
    const CommandResult r = run_dspbench_argv(
        {"sweep", "--grid", kTiny, "--profile", "smoke", "--only", "small", "--results", dir, "--no-paper"});
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "cannot write into '" + dir + "/" + sub + "': ")) << r.out;
    EXPECT_FALSE(contains(r.out, "running")) << "trained before refusing: " << r.out;
    EXPECT_FALSE(fs::exists(dir + "/results.csv"));
  }
}

}  // namespace
}  // namespace dspbench
