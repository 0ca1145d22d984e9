#include "core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <regex>

#include "core/dir_lock.hpp"
#include "core/error.hpp"
#include "core/process.hpp"
#include "core/provenance.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "dspbench_atomic_test";
  std::filesystem::remove_all(dir);
  make_directories(dir.string());
  const std::string path = (dir / "row.csv").string();
  write_file_atomically(path, "a,b\n1,2\n");
  write_file_atomically(path, "a,b\n3,4\n");
  EXPECT_EQ(read_file(path), "a,b\n3,4\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, UnwritableDirectoryIsNamed) {
  try {
    write_file_atomically("/nonexistent-dir/x.csv", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '/nonexistent-dir/x.csv'"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, MissingFileIsNamed) {
  try {
    read_file("/nonexistent-file.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read '/nonexistent-file.csv': no such file");
  }
}

TEST(Provenance, UnknownNameSuggestsNearest) {
  EXPECT_EQ(unknown_name_message("method", "dps", {"bc", "dp", "dsp"}),
            "unknown method 'dps'; did you mean 'dp'? (known: bc, dp, dsp)");
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(hex_digest("abc"), hex_digest("abc"));
  EXPECT_NE(hex_digest("abc"), hex_digest("abd"));
  bool has_commit = false;
  for (const auto& [k, v] : build_provenance()) has_commit = has_commit || (k == "git_commit" && !v.empty());
  EXPECT_TRUE(has_commit);
}


std::string fresh(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("dspbench_atomic_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string this_host() {
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  return host;
}

// A pid that certainly belongs to no process any more: a child that has exited and was reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

// Issue 20, case 3: the temporary is exclusive and unpredictable, so a symlink planted under the
// name earlier builds used (<out>.tmp.<host>.<pid>) or any other never redirects the write.
TEST(AtomicFile, APlantedSymlinkAtThePredictableTemporaryNameIsNeverFollowed) {
  const std::string dir = fresh("symlink");
  const std::string victim = dir + "/victim.txt", out = dir + "/row.csv";
  write_file_atomically(victim, "precious\n");
  const std::string predictable = out + ".tmp." + this_host() + "." + std::to_string(::getpid());
  std::filesystem::create_symlink(victim, predictable);
  write_file_atomically(out, "a,b\n1,2\n");
  EXPECT_EQ(read_file(victim), "precious\n");
  EXPECT_EQ(read_file(out), "a,b\n1,2\n");
  EXPECT_TRUE(std::filesystem::is_symlink(predictable));  // left alone, not written through
  // Whatever name the writer picked, it was not one of these.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3);  // victim, the symlink, the row: no temporary left behind
}

// Several files as one unit: when one cannot be written, none is changed.
TEST(AtomicFile, FilesWrittenAsOneUnitChangeNoneWhenOneFails) {
  const std::string dir = fresh("unit");
  write_file_atomically(dir + "/x.csv.filter.csv", "old log\n");
  const std::string message = testing::error_text([&] {
    write_files_atomically({{dir + "/x.csv.filter.csv", "new log\n"}, {dir + "/missing/x.csv", "row\n"}});
  });
  EXPECT_NE(message.find("cannot write '" + dir + "/missing/x.csv'"), std::string::npos) << message;
  EXPECT_EQ(read_file(dir + "/x.csv.filter.csv"), "old log\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  write_files_atomically({{dir + "/x.csv.filter.csv", "new log\n"}, {dir + "/x.csv", "row\n"}});
  EXPECT_EQ(read_file(dir + "/x.csv.filter.csv"), "new log\n");
  EXPECT_EQ(read_file(dir + "/x.csv"), "row\n");
}

// Issue 20, case 11: temporaries of writers killed by kill -9 are removed on the next run; those
// of live processes (this one, pid 1) and of other hosts stay. Issue 30, case 5: so do those of
// files the caller does not write, and symlinks named like a temporary; a dead writer's scratch
// directory goes with its files.
TEST(AtomicFile, StaleTemporariesOfDeadWritersAreRemoved) {
  const std::string dir = fresh("stale");
  const std::string host = this_host();
  const std::string dead = std::to_string(dead_pid());
  const std::vector<std::string> stale = {"x.csv.tmp." + host + "." + dead + ".0123456789abcdef",
                                          "y.csv.tmp." + host + "." + dead};  // the name older builds used
  const std::vector<std::string> kept = {"z.csv.tmp." + host + "." + std::to_string(::getpid()) + ".0123456789abcdef",
                                         "w.csv.tmp." + host + ".1.0123456789abcdef",
                                         "v.csv.tmp.elsewhere.example." + dead + ".0123456789abcdef", "results.csv",
                                         "thesis.tmp." + host + "." + dead};  // not a file the caller writes
  for (const auto& name : stale) write_file_atomically(dir + "/" + name, "partial");
  for (const auto& name : kept) write_file_atomically(dir + "/" + name, "keep");
  write_file_atomically(dir + "/victim.txt", "precious");
  const std::string link = "x.csv.meta.json.tmp." + host + "." + dead;
  std::filesystem::create_symlink(dir + "/victim.txt", dir + "/" + link);
  const std::string scratch = dir + "/.scratch.tmp." + host + "." + dead + ".0123456789abcdef";
  std::filesystem::create_directory(scratch);
  write_file_atomically(scratch + "/half.png", "partial");
  const auto ours = [](const std::string& target) {
    return target == "x.csv" || target == "y.csv" || target == "z.csv" || target == "w.csv" || target == "v.csv" ||
           target == "x.csv.meta.json";
  };
  EXPECT_EQ(remove_stale_temporaries(dir, ours), 3);
  for (const auto& name : stale) EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  for (const auto& name : kept) EXPECT_TRUE(file_exists(dir + "/" + name)) << name;
  EXPECT_TRUE(std::filesystem::is_symlink(dir + "/" + link));
  EXPECT_EQ(read_file(dir + "/victim.txt"), "precious");
  EXPECT_FALSE(std::filesystem::exists(scratch));
}

// A scratch directory is private (0700) and its files reach the parent only by rename: a symlink
// planted at the target is replaced, not followed.
TEST(AtomicFile, ScratchDirectoryPublishesByRenameOverAPlantedLink) {
  const std::string dir = fresh("scratch");
  write_file_atomically(dir + "/victim.txt", "precious");
  std::filesystem::create_symlink(dir + "/victim.txt", dir + "/figure.png");
  std::string path;
  {
    const ScratchDirectory scratch(dir);
    path = scratch.path();
    EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::all, std::filesystem::perms::owner_all);
    write_file_atomically(path + "/figure.png", "png");
    write_file_atomically(path + "/left.log", "log");
    EXPECT_TRUE(scratch.publish("figure.png"));
    EXPECT_FALSE(scratch.publish("missing.pdf"));
  }
  EXPECT_FALSE(std::filesystem::is_symlink(dir + "/figure.png"));
  EXPECT_EQ(read_file(dir + "/figure.png"), "png");
  EXPECT_EQ(read_file(dir + "/victim.txt"), "precious");
  EXPECT_FALSE(std::filesystem::exists(path));  // removed with what was left in it
}

// Issue 20, case 12 (the lock part): a second holder is refused and told who holds the lock.
TEST(DirectoryLock, ASecondHolderIsRefusedAndToldWhoHoldsIt) {
  const std::string dir = fresh("lock");
  {
    DirectoryLock first(dir, ".dspbench.lock", "first sweep");
    const pid_t child = ::fork();
    if (child == 0) {  // another process: flock locks belong to open files, so this must be one
      const std::string message = testing::error_text([&] { DirectoryLock second(dir, ".dspbench.lock", "second"); });
      const bool named = message.find("results directory '" + dir + "' is in use by pid " + std::to_string(::getppid()) +
                                      " on " + this_host()) != std::string::npos &&
                         message.find("(first sweep)") != std::string::npos;
      ::_exit(named ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the second lock was not refused with the holder's name";
  }
  DirectoryLock again(dir, ".dspbench.lock", "after release");  // released with its holder
}

// Issue 20, case 1: a program runs with an argument vector and a working directory; quotes,
// ';' and '$' in a directory name are just characters.
TEST(Process, RunsWithoutAShellInAnyDirectoryName) {
  const std::string parent = fresh("process");
  const std::string dir = parent + "/q/a'; touch PWNED; echo '$HOME";
  std::filesystem::create_directories(dir);
  ASSERT_FALSE(find_program("sh").empty());
  EXPECT_EQ(run_program({"touch", "made here"}, dir, "touch.log"), 0);
  EXPECT_TRUE(file_exists(dir + "/made here"));
  EXPECT_TRUE(file_exists(dir + "/touch.log"));
  EXPECT_EQ(run_program({"false"}, dir, "false.log"), 1);
  EXPECT_EQ(run_program({"no-such-program-dspbench"}, dir, "x.log"), -1);
  EXPECT_EQ(find_program("no-such-program-dspbench"), "");
  for (const auto& e : std::filesystem::recursive_directory_iterator(parent))
    EXPECT_NE(e.path().filename().string(), "PWNED") << e.path();
  EXPECT_FALSE(std::filesystem::exists("PWNED"));
}

// Issue 20, case 13: the Bullet version comes from Bullet's headers, never empty.
TEST(Provenance, RecordsTheBulletVersionFromItsHeaders) {
  std::string bullet;
  for (const auto& [k, v] : build_provenance())
    if (k == "bullet_version") bullet = v;
  EXPECT_TRUE(std::regex_match(bullet, std::regex("[1-9][0-9]*\\.[0-9]{2}"))) << "'" << bullet << "'";
}

}  // namespace
}  // namespace dspbench
