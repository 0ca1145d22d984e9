// What a user gets: an installed suite that runs from anywhere, and CSV files any CSV reader
// takes as they are.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "tests/benchmark/command.hpp"

namespace dspbench {
namespace {

namespace fs = std::filesystem;
using test_support::CommandResult;
using test_support::run_command;

// RFC 4180, as a generic CSV reader takes it: fields separated by ',', records by CRLF or LF,
// a field in double quotes may hold ',', newlines and "" for one quote. Returns the records, or
// sets `error` to what breaks the format.
std::vector<std::vector<std::string>> parse_rfc4180(const std::string& text, std::string& error) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c != '"') field += c;
      else if (i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else quoted = false;
    } else if (c == '"') {
      if (!field.empty() || was_quoted) {
        error = "a quote inside an unquoted field at byte " + std::to_string(i);
        return {};
      }
      quoted = was_quoted = true;
    } else if (c == ',') {
      record.push_back(field);
      field.clear();
      was_quoted = false;
    } else if (c == '\n' || (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
      if (c == '\r') ++i;
      record.push_back(field);
      records.push_back(record);
      record.clear();
      field.clear();
      was_quoted = false;
    } else {
      if (was_quoted) {
        error = "text after a closing quote at byte " + std::to_string(i);
        return {};
      }
      field += c;
    }
  }
  if (quoted) error = "an unterminated quoted field";
  if (!field.empty() || !record.empty()) {
    record.push_back(field);
    records.push_back(record);
  }
  return records;
}

// Every .csv under `dir`: plain RFC 4180, the header on line 1 (names unique and not a comment),
// every record as wide as the header, and the sidecar beside it checks out.
void expect_plain_csvs(const std::string& dir, const std::set<std::string>& must_have) {
  std::set<std::string> seen;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string path = e.path().string();
    if (!e.is_regular_file() || e.path().extension() != ".csv") continue;
    seen.insert(fs::relative(e.path(), dir).string());
    const std::string text = read_file(path);
    std::string error;
    const auto records = parse_rfc4180(text, error);
    ASSERT_EQ(error, "") << path;
    ASSERT_GE(records.size(), 1u) << path;
    const auto& header = records[0];
    EXPECT_NE(text[0], '#') << path << " starts with a comment line";
    EXPECT_EQ(std::set<std::string>(header.begin(), header.end()).size(), header.size())
        << path << ": line 1 is not a header of distinct names: " << text.substr(0, text.find('\n'));
    for (const auto& name : header) EXPECT_FALSE(name.empty()) << path << ": an empty column name on line 1";
    for (size_t r = 1; r < records.size(); ++r)
      EXPECT_EQ(records[r].size(), header.size()) << path << ": record " << r + 1;
    EXPECT_EQ(file_format::read_sealed(path, ""), text) << path;  // its sidecar matches
  }
  for (const auto& name : must_have) EXPECT_TRUE(seen.count(name)) << "no " << name << " under " << dir;
}

TEST(Files, EveryCsvASweepAndItsPageWriteIsPlainWithItsHeaderOnLine1) {
  const std::string dir = test_support::fresh_temp_dir("dspbench_plain_csv");
  const std::string tiny = std::string(DSPBENCH_SOURCE_DIR) + "/tests/benchmark/grids/tiny.toml";
  const CommandResult sweep =
      test_support::run_dspbench("sweep --grid " + tiny + " --profile smoke --jobs 2 --quiet --results " + dir);
  ASSERT_EQ(sweep.exit_code, 0) << sweep.out;
  const CommandResult page = test_support::run_dspbench("page --reps 200 --results " + dir);
  ASSERT_EQ(page.exit_code, 0) << page.out;
  expect_plain_csvs(dir, {"results.csv", "artefacts/small.csv", "artefacts/curves.csv", "artefacts/curves.data.csv",
                          "tables/small.csv", "report/tables/baselines.csv", "report/tables/mixes.csv"});
  // A cell's cache file, its filter log and its filter diagnosis are plain too.
  int cells = 0, filter_logs = 0, diagnoses = 0;
  for (const auto& e : fs::directory_iterator(dir + "/cells")) {
    const std::string name = e.path().filename().string();
    cells += name.ends_with(".csv") && !name.ends_with(".filter.csv") && !name.ends_with(".diagnosis.csv");
    filter_logs += name.ends_with(".filter.csv");
    diagnoses += name.ends_with(".diagnosis.csv");
  }
  EXPECT_EQ(cells, 6);
  EXPECT_GE(filter_logs, 1);
  EXPECT_EQ(diagnoses, filter_logs);
}

TEST(Install, AnInstalledSuiteRunsASmokeSweepFromAnotherDirectory) {
  const std::string work = test_support::fresh_temp_dir("dspbench_install");
  const std::string prefix = work + "/prefix", results = work + "/results";
  const CommandResult install =
      run_command(std::string(DSPBENCH_CMAKE) + " --install " + DSPBENCH_BUILD_DIR + " --prefix " + prefix);
  ASSERT_EQ(install.exit_code, 0) << install.out;
  for (const char* file : {"bin/dspbench", "bin/dspbench_micro", "share/dspbench/profiles/smoke.toml",
                           "share/dspbench/profiles/paper.toml", "share/dspbench/grids/paper.toml",
                           "share/dspbench/paper/reported.csv", "share/dspbench/paper/README.md"})
    EXPECT_TRUE(file_exists(prefix + "/" + file)) << file << " is not installed:\n" << install.out;

  // From /, with nothing but the prefix: the binary finds its data relative to itself.
  const std::string bin = prefix + "/bin/dspbench";
  const CommandResult sweep = run_command("cd / && env -u DSPBENCH_DATA_DIR " + bin +
                                          " sweep --only needle_reach --profile smoke --jobs 2 --quiet --results " + results);
  ASSERT_EQ(sweep.exit_code, 0) << sweep.out;
  EXPECT_NE(sweep.out.find("12 cells: 0 cached, 12 computed, 0 failed"), std::string::npos) << sweep.out;
  const std::string csv = read_file(results + "/results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find("success_rate"), std::string::npos) << header;
  const std::string latex = read_file(results + "/tables/needle_reach.tex");
  EXPECT_NE(latex.find("paper 1.00"), std::string::npos) << latex;  // the installed paper numbers
  if (file_exists("/usr/bin/python3")) {  // the README's one-liner, as a pandas or csv user runs it
    const CommandResult py = run_command(
        "/usr/bin/python3 -c \"import csv; print(float(next(csv.DictReader(open('" + results +
        "/results.csv')))['success_rate']))\"");
    EXPECT_EQ(py.exit_code, 0) << py.out;
    EXPECT_NE(py.out.find('.'), std::string::npos) << py.out;
  }

  // Without the paper's numbers the page refuses, naming the file, unless told not to compare.
  const std::string reported = prefix + "/share/dspbench/paper/reported.csv";
  fs::remove(reported);
  const CommandResult refused = run_command("cd / && " + bin + " page --reps 200 --results " + results);
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_NE(refused.out.find("cannot read the paper's numbers '" + reported + "': no such file"), std::string::npos)
      << refused.out;
  EXPECT_NE(refused.out.find("--no-paper"), std::string::npos) << refused.out;
  const CommandResult without = run_command("cd / && " + bin + " page --no-paper --reps 200 --results " + results);
  EXPECT_EQ(without.exit_code, 0) << without.out;
  EXPECT_NE(read_file(results + "/report/report.html").find("not compared (--no-paper)"), std::string::npos);

  // A data directory named by the environment wins, and a wrong one is named.
  const CommandResult wrong = run_command("cd / && DSPBENCH_DATA_DIR=" + work + " " + bin + " sweep --dry-run --profile smoke");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.out;
  EXPECT_NE(wrong.out.find("DSPBENCH_DATA_DIR='" + work + "' is not a dspbench data directory"), std::string::npos)
      << wrong.out;
}

}  // namespace
}  // namespace dspbench
