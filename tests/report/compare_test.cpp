// dspbench compare: a regression planted in a copy of a results set is caught; an unchanged
// copy passes.
#include "report/compare.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "core/error.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

using testing::FakeRow;

std::string copy_results(const std::string& from, const std::string& name) {
  const std::string to = testing::fresh_dir(name);
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  return to;
}

// Plants a regression: every score of the matching rows drops by `drop` (clamped at 0).
void plant(const std::string& dir, const std::string& task, const std::string& method, const std::string& noise, double drop) {
  const std::string path = dir + "/results.csv";
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string line, text;
  std::getline(in, line);
  text = line + "\n";
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    size_t start = 0;
    for (size_t p; (p = line.find(',', start)) != std::string::npos; start = p + 1) f.push_back(line.substr(start, p - start));
    f.push_back(line.substr(start));
    if (f[0] == task && f[1] == method && f[4] == noise) f[8] = std::to_string(std::max(0.0, std::stod(f[8]) - drop));
    for (size_t i = 0; i < f.size(); ++i) text += (i ? "," : "") + f[i];
    text += "\n";
  }
  file_format::write_sealed(path, "results", text);
}

const CellComparison* find(const Comparison& c, const std::string& needle) {
  for (const auto& x : c.cells)
    if (x.cell.find(needle) != std::string::npos) return &x;
  return nullptr;
}

TEST(Compare, UnchangedCopyPasses) {
  const std::string base = testing::fresh_dir("cmp_base");
  testing::write_fake_results(base, testing::plausible);
  const std::string same = copy_results(base, "cmp_same");
  CompareOptions o;
  o.reps = 2000;
  const Comparison c = compare_results(base, same, o);
  EXPECT_EQ(c.regressions, 0) << comparison_text(c);
  for (const auto& x : c.cells) {
    EXPECT_EQ(x.status, "unchanged") << x.cell;
    EXPECT_DOUBLE_EQ(x.difference.point, 0.0);
    EXPECT_LE(x.difference.low, 0.0);
    EXPECT_GE(x.difference.high, 0.0);
    EXPECT_DOUBLE_EQ(x.improvement.point, 0.5);
  }
  EXPECT_FALSE(c.speed_note.empty());
}

TEST(Compare, PlantedRegressionIsCaught) {
  const std::string base = testing::fresh_dir("cmp_base2");
  testing::write_fake_results(base, testing::plausible);
  const std::string worse = copy_results(base, "cmp_worse");
  plant(worse, "NeedlePick", "dp", "gaussian", 0.25);
  CompareOptions o;
  o.reps = 2000;
  const Comparison c = compare_results(base, worse, o);
  EXPECT_GE(c.regressions, 1) << comparison_text(c);
  const CellComparison* hit = find(c, "task=NeedlePick method=dp clean=25 perturbed=25 noise=gaussian");
  ASSERT_NE(hit, nullptr);
  EXPECT_TRUE(hit->regression);
  EXPECT_EQ(hit->status, "regression");
  EXPECT_LT(hit->difference.high, 0.0);
  EXPECT_NEAR(hit->difference.point, -0.25, 0.051);
  EXPECT_LT(hit->improvement.high, 0.5);
  EXPECT_EQ(hit->artefact, "noise_types");
  // the untouched cells stay unchanged
  const CellComparison* other = find(c, "task=NeedleReach method=dp clean=25 perturbed=25 noise=gaussian");
  ASSERT_NE(other, nullptr);
  EXPECT_FALSE(other->regression);
  // a margin larger than the drop lets it through
  o.margin = 0.5;
  EXPECT_EQ(compare_results(base, worse, o).regressions, 0);
  // a lost cell is a regression too
  const std::string lost = copy_results(base, "cmp_lost");
  std::istringstream in(file_format::read_sealed(lost + "/results.csv", "results"));
  std::string text, line;
  while (std::getline(in, line))
    if (line.rfind("NeedleReach,bc,10,", 0) != 0) text += line + "\n";
  file_format::write_sealed(lost + "/results.csv", "results", text);
  o.margin = 0;
  const Comparison l = compare_results(base, lost, o);
  const CellComparison* gone = find(l, "task=NeedleReach method=bc clean=10 ");
  ASSERT_NE(gone, nullptr);
  EXPECT_EQ(gone->status, "missing in candidate");
  EXPECT_GE(l.regressions, 1);
}

TEST(Compare, SpeedFromGoogleBenchmarkJson) {
  const std::string dir = testing::fresh_dir("cmp_speed");
  auto bench = [&](const std::string& name, double t) {
    nlohmann::json j;
    j["context"] = {{"num_cpus", 2}};
    j["benchmarks"] = {{{"name", "BM_Stage1Step"}, {"run_name", "BM_Stage1Step"}, {"run_type", "iteration"}, {"real_time", t}, {"time_unit", "us"}},
                       {{"name", "BM_EnvStep"}, {"run_name", "BM_EnvStep"}, {"run_type", "iteration"}, {"real_time", 5.0}, {"time_unit", "us"}}};
    write_file_atomically(dir + "/" + name, j.dump());
    return dir + "/" + name;
  };
  const auto s = compare_benchmarks(bench("a.json", 100), bench("b.json", 150), 0.25);
  ASSERT_EQ(s.size(), 2u);
  for (const auto& x : s) {
    if (x.name == "BM_Stage1Step") {
      EXPECT_TRUE(x.regression);
      EXPECT_DOUBLE_EQ(x.ratio, 1.5);
    } else {
      EXPECT_FALSE(x.regression);
    }
  }
  // Three repetitions, one of them slowed by load: the fastest is compared.
  nlohmann::json reps;
  reps["benchmarks"] = nlohmann::json::array();
  for (double t : {300.0, 104.0, 180.0})
    reps["benchmarks"].push_back({{"name", "BM_Stage1Step"}, {"run_name", "BM_Stage1Step"}, {"run_type", "iteration"},
                                  {"real_time", t}, {"time_unit", "us"}});
  reps["benchmarks"].push_back({{"name", "BM_Stage1Step_mean"}, {"run_name", "BM_Stage1Step"}, {"run_type", "aggregate"},
                                {"real_time", 194.7}, {"time_unit", "us"}});
  write_file_atomically(dir + "/reps.json", reps.dump());
  const auto r = compare_benchmarks(bench("a.json", 100), dir + "/reps.json", 0.25);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].candidate, 104.0);
  EXPECT_FALSE(r[0].regression);
  write_file_atomically(dir + "/bad.json", "{\"x\": 1}");
  try {
    compare_benchmarks(dir + "/bad.json", dir + "/a.json", 0.25);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no 'benchmarks' array"), std::string::npos) << e.what();
  }
}

int run_status(const std::string& args, std::string& out) {
  std::FILE* p = popen((std::string(DSPBENCH_BINARY) + " " + args + " 2>&1").c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(CompareCommand, ExitsNonZeroOnARegressionOnly) {
  if (!std::filesystem::exists(DSPBENCH_BINARY)) GTEST_SKIP() << "dspbench not built: " << DSPBENCH_BINARY;
  const std::string base = testing::fresh_dir("cmpcli_base");
  testing::write_fake_results(base, testing::plausible);
  const std::string same = copy_results(base, "cmpcli_same");
  const std::string worse = copy_results(base, "cmpcli_worse");
  plant(worse, "NeedleReach", "dsp", "type1", 0.3);
  std::string out;
  EXPECT_EQ(run_status("compare --baseline " + base + " --candidate " + same + " --reps 1000", out), 0) << out;
  EXPECT_NE(out.find("0 regression(s)"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_status("compare --baseline " + base + " --candidate " + worse + " --reps 1000 --json", out), 1) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_GE(j["regressions"].get<int>(), 1);
  out.clear();
  EXPECT_EQ(run_status("compare --baseline /nonexistent --candidate " + same, out), 2);
  EXPECT_NE(out.find("cannot read results '/nonexistent/results.csv': no such file"), std::string::npos) << out;
}

}  // namespace
}  // namespace dspbench::report
