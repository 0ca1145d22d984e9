// dspbench compare: a regression planted in a copy of a results set is caught; an unchanged
// copy passes.
#include "report/compare.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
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

const ArtefactVerdict* artefact(const Comparison& c, const std::string& name) {
  for (const auto& a : c.artefacts)
    if (a.artefact == name) return &a;
  return nullptr;
}

// Drops every score of `method` in every cell belonging to `artefact`.
void plant_in_artefact(const std::string& dir, const std::string& artefact_name, const std::string& method, double drop) {
  const std::string path = dir + "/results.csv";
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string line, text;
  std::getline(in, line);
  text = line + "\n";
  for (const auto& r : read_results(path)) {
    std::getline(in, line);
    const auto a = artefacts_of(r, testing::paper_layout().tables);
    if (r.method == method && std::find(a.begin(), a.end(), artefact_name) != a.end()) {
      std::vector<std::string> f;
      size_t start = 0;
      for (size_t p; (p = line.find(',', start)) != std::string::npos; start = p + 1) f.push_back(line.substr(start, p - start));
      f.push_back(line.substr(start));
      f[8] = std::to_string(std::max(0.0, std::stod(f[8]) - drop));
      line.clear();
      for (size_t i = 0; i < f.size(); ++i) line += (i ? "," : "") + f[i];
    }
    text += line + "\n";
  }
  file_format::write_sealed(path, "results", text);
}

TEST(Compare, UnchangedCopyPasses) {
  const std::string base = testing::fresh_dir("cmp_base");
  testing::write_fake_results(base, testing::plausible);
  const std::string same = copy_results(base, "cmp_same");
  CompareOptions o;
  o.tables = testing::paper_layout().tables;
  o.reps = 2000;
  o.permutations = 2000;
  const Comparison c = compare_results(base, same, o);
  EXPECT_EQ(c.regressions, 0) << comparison_text(c);
  EXPECT_FALSE(c.artefacts.empty());
  for (const auto& a : c.artefacts) {
    EXPECT_FALSE(a.regression) << a.artefact;
    EXPECT_DOUBLE_EQ(a.difference, 0.0);
    EXPECT_GT(a.p, 0.3) << a.artefact;  // no change is the middle of the permutation distribution
  }
  for (const auto& x : c.cells) {
    EXPECT_EQ(x.status, "unchanged") << x.cell;
    EXPECT_DOUBLE_EQ(x.difference.point, 0.0);
    EXPECT_LE(x.difference.low, 0.0);
    EXPECT_GE(x.difference.high, 0.0);
    EXPECT_DOUBLE_EQ(x.improvement.point, 0.5);
  }
  EXPECT_FALSE(c.speed_note.empty());
}

TEST(Compare, DropAcrossOneArtefactIsCaughtAndNamed) {
  const std::string base = testing::fresh_dir("cmp_base2");
  testing::write_fake_results(base, testing::plausible);
  const std::string worse = copy_results(base, "cmp_worse");
  plant_in_artefact(worse, "demo_counts", "dsp", 0.10);
  CompareOptions o;
  o.tables = testing::paper_layout().tables;
  o.reps = 2000;
  o.permutations = 2000;
  const Comparison c = compare_results(base, worse, o);
  const ArtefactVerdict* hit = artefact(c, "demo_counts");
  ASSERT_NE(hit, nullptr) << comparison_text(c);
  EXPECT_TRUE(hit->regression) << comparison_text(c);
  EXPECT_NEAR(hit->difference, -0.05, 1e-9);  // half of its cells are DSP's
  EXPECT_LE(hit->p_holm, o.alpha);
  EXPECT_GE(hit->p_holm, hit->p);
  EXPECT_GE(c.regressions, 1);
  EXPECT_NE(comparison_text(c).find("demo_counts  regression"), std::string::npos) << comparison_text(c);
  // an artefact without the drop stays ok
  const ArtefactVerdict* other = artefact(c, "noise_types");
  ASSERT_NE(other, nullptr);
  EXPECT_FALSE(other->regression);
  // a tolerated drop larger than the planted one lets it through
  o.margin = 0.2;
  EXPECT_EQ(compare_results(base, worse, o).regressions, 0);
  // one cell's drop is information: its q is shown, the artefact decides
  const std::string one = copy_results(base, "cmp_one");
  plant(one, "NeedlePick", "dp", "gaussian", 0.25);
  o.margin = 0;
  const Comparison single = compare_results(base, one, o);
  const CellComparison* cell = find(single, "task=NeedlePick method=dp clean=25 perturbed=25 noise=gaussian");
  ASSERT_NE(cell, nullptr);
  EXPECT_FALSE(cell->regression);
  EXPECT_NEAR(cell->difference.point, -0.25, 0.051);
  EXPECT_LT(cell->p, 0.01);  // 5 + 5 runs, all lower: p = 1/252 up to Monte Carlo error
  EXPECT_GE(cell->q, cell->p);
  // a lost cell is a regression
  const std::string lost = copy_results(base, "cmp_lost");
  std::istringstream in(file_format::read_sealed(lost + "/results.csv", "results"));
  std::string text, line;
  while (std::getline(in, line))
    if (line.rfind("NeedleReach,bc,10,", 0) != 0) text += line + "\n";
  file_format::write_sealed(lost + "/results.csv", "results", text);
  const Comparison l = compare_results(base, lost, o);
  const CellComparison* gone = find(l, "task=NeedleReach method=bc clean=10 ");
  ASSERT_NE(gone, nullptr);
  EXPECT_EQ(gone->status, "missing in candidate");
  EXPECT_EQ(gone->artefact, "demo_counts");
  EXPECT_TRUE(gone->regression);
  EXPECT_GE(l.regressions, 1);
}

// A set holding both readings of DSP's filter (only D̃ filtered, and D filtered too) is two cells
// per setting: a key without filter_clean paired one reading's seeds with the other's, so a drop
// in one reading was averaged into, or overwritten by, the other's runs, and a lost reading was
// never missed.
TEST(Compare, TheTwoFilterReadingsAreSeparateCells) {
  auto write = [](const std::string& dir, double default_score, double clean_too_score, bool with_clean_too) {
    std::string text = "task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,eval_episodes,"
                       "config_hash,profile,filter_clean\n";
    for (int s = 1; s <= 5; ++s) {
      const std::string seed = std::to_string(s);
      text += "NeedlePick,dsp,25,25,gaussian,mean,online," + seed + "," + std::to_string(default_score + 0.01 * s) +
              ",ok,20,hd" + seed + ",fake,false\n";
      if (with_clean_too)
        text += "NeedlePick,dsp,25,25,gaussian,mean,online," + seed + "," + std::to_string(clean_too_score + 0.01 * s) +
                ",ok,20,hc" + seed + ",fake,true\n";
    }
    file_format::write_sealed(dir + "/results.csv", "results", text);
  };
  const std::string base = testing::fresh_dir("cmp_readings_base");
  const std::string worse = testing::fresh_dir("cmp_readings_worse");
  const std::string lost = testing::fresh_dir("cmp_readings_lost");
  write(base, 0.8, 0.3, true);
  write(worse, 0.8, 0.1, true);  // only the D-filtered-too reading drops
  write(lost, 0.8, 0.3, false);
  CompareOptions o;
  o.reps = 500;
  o.permutations = 2000;
  const std::string setting = "task=NeedlePick method=dsp clean=25 perturbed=25 noise=gaussian threshold=mean mode=online";
  const Comparison same = compare_results(base, base, o);
  ASSERT_EQ(same.cells.size(), 2u) << comparison_text(same);
  const CellComparison* plain = nullptr;
  const CellComparison* clean_too = nullptr;
  for (const auto& x : same.cells) (x.cell == setting ? plain : clean_too) = &x;
  ASSERT_NE(plain, nullptr) << comparison_text(same);
  ASSERT_NE(clean_too, nullptr) << comparison_text(same);
  EXPECT_EQ(clean_too->cell, setting + " filter_clean=true");
  EXPECT_EQ(plain->baseline_runs, 5);
  EXPECT_EQ(clean_too->baseline_runs, 5);
  EXPECT_NEAR(plain->baseline_iqm, 0.83, 1e-9);  // seeds 2..4 of 0.81..0.85
  EXPECT_NEAR(clean_too->baseline_iqm, 0.33, 1e-9);
  EXPECT_EQ(same.regressions, 0) << comparison_text(same);

  const Comparison drop = compare_results(base, worse, o);
  ASSERT_EQ(drop.cells.size(), 2u) << comparison_text(drop);
  for (const auto& x : drop.cells) {
    if (x.cell == setting) {
      EXPECT_DOUBLE_EQ(x.difference.point, 0.0) << comparison_text(drop);
      EXPECT_EQ(x.status, "unchanged") << comparison_text(drop);
    } else {
      EXPECT_EQ(x.cell, setting + " filter_clean=true");
      EXPECT_NEAR(x.difference.point, -0.2, 1e-9) << comparison_text(drop);
      EXPECT_EQ(x.status, "lower") << comparison_text(drop);
    }
  }

  const Comparison gone = compare_results(base, lost, o);
  const CellComparison* missing = find(gone, "filter_clean=true");
  ASSERT_NE(missing, nullptr) << comparison_text(gone);
  EXPECT_EQ(missing->status, "missing in candidate");
  EXPECT_TRUE(missing->regression);
  EXPECT_GE(gone.regressions, 1) << comparison_text(gone);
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
  ASSERT_EQ(r.size(), 2u);  // map order: BM_EnvStep, then BM_Stage1Step
  EXPECT_DOUBLE_EQ(r[1].candidate, 104.0);
  EXPECT_FALSE(r[1].regression);
  // A benchmark the candidate lost is a regression (issue 30, case 9), as a lost cell is.
  EXPECT_EQ(r[0].name, "BM_EnvStep");
  EXPECT_TRUE(r[0].regression);
  EXPECT_EQ(r[0].note, "missing in " + dir + "/reps.json");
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
  plant_in_artefact(worse, "mixes", "dsp", 0.3);
  std::string out;
  EXPECT_EQ(run_status("compare --baseline " + base + " --candidate " + same + " --reps 1000", out), 0) << out;
  EXPECT_NE(out.find("0 regression(s)"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_status("compare --baseline " + base + " --candidate " + worse + " --reps 1000 --json", out), 1) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_GE(j["regressions"].get<int>(), 1);
  bool named = false;
  for (const auto& a : j["artefacts"]) named = named || (a["artefact"] == "mixes" && a["regression"].get<bool>());
  EXPECT_TRUE(named) << out;
  out.clear();
  EXPECT_EQ(run_status("compare --baseline " + base + " --candidate " + same + " --alpha 1.5", out), 2) << out;
  EXPECT_NE(out.find("--alpha must be a finite number in [0, 1], got 1.5"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_status("compare --baseline /nonexistent --candidate " + same, out), 2);
  EXPECT_NE(out.find("cannot read results '/nonexistent/results.csv': no such file"), std::string::npos) << out;
}

}  // namespace
}  // namespace dspbench::report
