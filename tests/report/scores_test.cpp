// dspbench stats: the tidy score reader, its errors, the rliable test vectors through it, and
// the subcommand itself.
#include "report/scores.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace dspbench::report {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "dspbench_scores_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path.string();
}

std::string error_of(const std::string& path) {
  try {
    read_scores(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// rliable tests/rliable/metrics_test.py: X = [[1,2],[2,2],[1,1],[2,1]], Y = [[1,1],[2,2],[3,3]]
// (rows runs, columns tasks) → IQM 1.5 and 2; as a tidy file with an extra column.
std::string rliable_csv() {
  std::string s = "method,task,seed,score,note\n";
  const double x[4][2] = {{1, 2}, {2, 2}, {1, 1}, {2, 1}};
  const double y[3][2] = {{1, 1}, {2, 2}, {3, 3}};
  for (int r = 0; r < 4; ++r)
    for (int t = 0; t < 2; ++t) s += "X,task" + std::to_string(t) + "," + std::to_string(r) + "," + std::to_string(x[r][t]) + ",a\n";
  for (int r = 0; r < 3; ++r)
    for (int t = 0; t < 2; ++t) s += "Y,task" + std::to_string(t) + "," + std::to_string(r) + "," + std::to_string(y[r][t]) + ",b\n";
  return s;
}

TEST(Scores, RliableVectorsThroughTheTidyReader) {
  const auto scores = read_scores(write_temp("rliable.csv", rliable_csv()));
  ASSERT_EQ(scores.size(), 2u);
  const ScoreMatrix& x = scores.at("X").scores;
  EXPECT_EQ(x.runs(), 4u);
  EXPECT_EQ(x.tasks(), 2u);
  EXPECT_DOUBLE_EQ(iqm(x), 1.5);
  EXPECT_DOUBLE_EQ(mean(x), 1.5);
  EXPECT_DOUBLE_EQ(median(x), 1.5);
  EXPECT_DOUBLE_EQ(iqm(scores.at("Y").scores), 2.0);
  EXPECT_NEAR(probability_of_improvement(x, scores.at("Y").scores), 1.0 / 3.0, 1e-15);
  const auto summary = summarise_scores(scores, 7, 2000);
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0].method, "X");
  EXPECT_DOUBLE_EQ(summary[0].iqm.point, 1.5);
  EXPECT_LE(summary[0].iqm.low, 1.5);
  EXPECT_GE(summary[0].iqm.high, 1.5);
  EXPECT_EQ(summary[0].n_runs, 4);
  EXPECT_EQ(summary[0].n_tasks, 2);
  // same seed, same interval
  const auto again = summarise_scores(scores, 7, 2000);
  EXPECT_EQ(again[0].iqm.low, summary[0].iqm.low);
  const auto j = nlohmann::json::parse(summary_json(summary));
  EXPECT_DOUBLE_EQ(j["Y"]["iqm"].get<double>(), 2.0);
  EXPECT_EQ(j["X"]["n_runs"].get<int>(), 4);
  EXPECT_TRUE(j["X"].contains("ci_low") && j["X"].contains("ci_high") && j["X"].contains("n_tasks"));
}

TEST(Scores, RunsAreOrderedBySeedWithinATask) {
  const auto scores = read_scores(write_temp("order.csv", "task,score,seed,method\nA,0.3,3,m\nA,0.1,1,m\nA,0.2,2,m\n"));
  const auto column = scores.at("m").scores.task(0);
  EXPECT_EQ(column[0], 0.1);
  EXPECT_EQ(column[2], 0.3);
}

TEST(Scores, MissingFileIsNamed) {
  EXPECT_EQ(error_of("/nonexistent/scores.csv"), "cannot read scores '/nonexistent/scores.csv': no such file");
}

TEST(Scores, EmptyFileIsNamed) {
  const std::string path = write_temp("empty.csv", "");
  EXPECT_EQ(error_of(path), "cannot read scores '" + path +
                                "': the file is empty (expected a header with method,task,seed,score)");
}

TEST(Scores, HeaderOnlyIsAnError) {
  const std::string path = write_temp("header.csv", "method,task,seed,score\n");
  EXPECT_EQ(error_of(path), "cannot read scores '" + path + "': no score rows after the header");
}

TEST(Scores, MissingColumnIsNamed) {
  const std::string path = write_temp("nocol.csv", "method,task,seed\nm,A,1\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find("cannot read scores '" + path + "'"), std::string::npos) << e;
  EXPECT_NE(e.find("score"), std::string::npos) << e;
}

TEST(Scores, NonNumericScoreNamesFileAndRow) {
  const std::string path = write_temp("nan.csv", "method,task,seed,score\nm,A,1,0.5\nm,A,2,abc\n");
  EXPECT_EQ(error_of(path), path + ":3: score 'abc' is not a number");
  const std::string partial = write_temp("partial.csv", "method,task,seed,score\nm,A,1,0.5x\n");
  EXPECT_EQ(error_of(partial), partial + ":2: score '0.5x' is not a number");
  const std::string inf = write_temp("inf.csv", "method,task,seed,score\nm,A,1,inf\n");
  EXPECT_EQ(error_of(inf), inf + ":2: score 'inf' is not finite");
  const std::string empty = write_temp("emptyscore.csv", "method,task,seed,score\nm,A,1,\n");
  EXPECT_EQ(error_of(empty), empty + ":2: score '' is not a number");
}

TEST(Scores, BadSeedNamesFileAndRow) {
  const std::string path = write_temp("seed.csv", "method,task,seed,score\nm,A,one,0.5\n");
  EXPECT_EQ(error_of(path), path + ":2: seed 'one' is not a non-negative integer");
}

TEST(Scores, RepeatedSeedNamesBothRows) {
  const std::string path = write_temp("dup.csv", "method,task,seed,score\nm,A,1,0.5\nm,A,1,0.6\n");
  EXPECT_EQ(error_of(path), path + ":3: method 'm', task 'A', seed 1 repeats line 2");
}

TEST(Scores, UnequalRunCountsNameFileAndRow) {
  const std::string path =
      write_temp("unequal.csv", "method,task,seed,score\nm,A,1,0.5\nm,A,2,0.6\nm,A,3,0.7\nm,B,1,0.5\nm,B,2,0.5\n");
  EXPECT_EQ(error_of(path), path +
                                ":5: method 'm' has 2 run(s) on task 'B' (first row at this line) but 3 on task 'A' (first "
                                "row at line 2); the stratified bootstrap needs the same number of runs on every task");
  // different methods may have different run counts
  const auto ok = read_scores(write_temp("two.csv", "method,task,seed,score\nm,A,1,0.5\nn,A,1,0.5\nn,A,2,0.5\n"));
  EXPECT_EQ(ok.at("n").scores.runs(), 2u);
}

// ---- the subcommand ---------------------------------------------------------------------

struct CliRun {
  int status;
  std::string out;
};
CliRun run(const std::string& args) {
  const std::string cmd = std::string(DSPBENCH_BINARY) + " " + args + " 2>&1";
  CliRun r{0, ""};
  std::FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(StatsCommand, PrintsOneRowPerMethodAndJson) {
  if (!std::filesystem::exists(DSPBENCH_BINARY)) GTEST_SKIP() << "dspbench not built: " << DSPBENCH_BINARY;
  const std::string path = write_temp("cli.csv", rliable_csv());
  const CliRun text = run("stats --scores " + path + " --reps 1000 --seed 3");
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("method"), std::string::npos);
  EXPECT_NE(text.out.find("n_tasks"), std::string::npos);
  EXPECT_NE(text.out.find("X                      1.5000"), std::string::npos) << text.out;
  const CliRun json = run("stats --scores " + path + " --reps 1000 --seed 3 --json --confidence 0.9");
  ASSERT_EQ(json.status, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_DOUBLE_EQ(j["X"]["iqm"].get<double>(), 1.5);
  EXPECT_EQ(j["Y"]["n_runs"].get<int>(), 3);
  const CliRun bad = run("stats --scores " + write_temp("clibad.csv", "method,task,seed,score\nm,A,1,x\n"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("clibad.csv:2: score 'x' is not a number"), std::string::npos) << bad.out;
  const CliRun missing = run("stats --scores /nonexistent/s.csv");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("cannot read scores '/nonexistent/s.csv': no such file"), std::string::npos);
  const CliRun conf = run("stats --scores " + path + " --confidence 1.5");
  EXPECT_EQ(conf.status, 2);
  EXPECT_NE(conf.out.find("--confidence must be a finite number in [0, 1], got 1.5"), std::string::npos) << conf.out;
}

}  // namespace
}  // namespace dspbench::report
