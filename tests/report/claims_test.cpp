// The claim check: relative gains as the paper computes them, verdicts only on a claim's whole
// task set, and the paper's own table reproducing its own headline figures.
#include "report/claims.hpp"

#include <gtest/gtest.h>

#include "core/atomic_file.hpp"
#include "report/page.hpp"
#include "tests/report/fixtures.hpp"

namespace dspbench::report {
namespace {

const ClaimCheck& find_claim(const std::vector<ClaimCheck>& claims, const std::string& needle) {
  for (const auto& c : claims)
    if (c.claim.find(needle) != std::string::npos) return c;
  static const ClaimCheck none{"(not found: " + needle + ")", "", "", "", ""};
  return none;
}

// The claims grids/paper.toml declares, checked.
std::vector<ClaimCheck> paper_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs, uint64_t seed, int reps,
                                     const std::map<std::string, PaperValue>& reported = {}) {
  return check_claims(testing::paper_layout().claims, results, logs, seed, reps, reported);
}

TEST(ReportClaims, ThePapersOwnTableReproducesItsGains) {
  const std::string reported_path = testing::reported_csv_path();
  if (!file_exists(reported_path)) GTEST_SKIP() << "no " << reported_path;
  const std::string dir = testing::fresh_dir("claims_paper_table");
  EXPECT_EQ(testing::write_paper_noise_types(dir, reported_path, 5), 70);  // 6 tasks × 12 columns, NeedleReach Type 3 empty
  const auto reported = read_reported(reported_path);
  const auto claims = paper_claims(read_results(dir + "/results.csv"), {}, 1, 2000, reported);
  const ClaimCheck& action = find_claim(claims, "+31 %");
  const ClaimCheck& trajectory = find_claim(claims, "+28 %");
  EXPECT_EQ(action.verdict, "reproduced") << action.evidence;
  EXPECT_EQ(trajectory.verdict, "reproduced") << trajectory.evidence;
  // The point estimates are the paper's own figures, computed as it computes them.
  EXPECT_NE(action.evidence.find("gain +30.8 %"), std::string::npos) << action.evidence;
  EXPECT_NE(action.evidence.find("over 18 cells of 6 tasks, 5 / 5 runs"), std::string::npos) << action.evidence;
  EXPECT_NE(trajectory.evidence.find("gain +27.8 %"), std::string::npos) << trajectory.evidence;
  EXPECT_NE(trajectory.evidence.find("over 17 cells of 6 tasks"), std::string::npos) << trajectory.evidence;
  for (const auto& c : claims) {
    EXPECT_FALSE(c.data.empty()) << c.claim;
    EXPECT_FALSE(c.test.empty()) << c.claim;
  }
  // No clean-data runs in this set: the baselines claims say which part is missing.
  EXPECT_EQ(find_claim(claims, "outperforms the baselines").verdict, "inconclusive: 0 of 6 tasks run");
  EXPECT_EQ(find_claim(claims, "+355 %").verdict, "inconclusive: 0 of 1 tasks run");

  // The page says the same.
  ReportOptions o;
  o.reps = 500;
  o.gnuplot = "";
  o.reported_csv = reported_path;
  const ReportFiles files = write_report(dir, "", testing::paper_layout(), o);
  const std::string md = read_file(dir + "/report/claims.md");
  const auto row = [&](const std::string& needle) {
    const auto at = md.find(needle);
    return at == std::string::npos ? std::string() : md.substr(at, md.find('\n', at) - at);
  };
  EXPECT_NE(row("+31 % average").find("| reproduced |"), std::string::npos) << row("+31 % average");
  EXPECT_NE(row("+28 % average").find("| reproduced |"), std::string::npos) << row("+28 % average");
  EXPECT_NE(read_file(files.page).find("<td class=\"reproduced\">reproduced</td>"), std::string::npos);
}

TEST(ReportClaims, OneTaskIsInconclusiveNotAVerdict) {
  const std::string dir = testing::fresh_dir("claims_one_task");
  testing::write_fake_results(dir, testing::plausible, 3, {"NeedleReach"});
  const auto claims = paper_claims(read_results(dir + "/results.csv"), {}, 1, 500);
  const ClaimCheck& action = find_claim(claims, "+31 %");
  EXPECT_EQ(action.verdict, "inconclusive: 0 of 6 tasks run (1 of 18 cells)") << action.evidence;  // no Poisson/Uniform
  EXPECT_NE(action.evidence.find("has runs for 1 of the 18 cells it needs"), std::string::npos) << action.evidence;
  EXPECT_EQ(find_claim(claims, "outperforms the baselines").verdict, "inconclusive: 1 of 6 tasks run");
  EXPECT_EQ(find_claim(claims, "Online filtering").verdict, "inconclusive: 1 of 6 tasks run");
  EXPECT_EQ(find_claim(claims, "saturates").verdict, "inconclusive: 1 of 6 tasks run");
}

// All noise conditions on all six tasks, with a chosen DSP / Perturbed pair of scores.
std::string write_noise_grid(const std::string& name, double dsp, double dp) {
  const std::string dir = testing::fresh_dir(name);
  std::ostringstream out;
  out << testing::kResultsHeader;
  for (const auto& task : testing::kManipulationTasks)
    for (const std::string noise : {"gaussian", "poisson", "uniform", "type1", "type2", "type3"}) {
      if (task == "NeedleReach" && noise == "type3") continue;
      for (int s = 1; s <= 5; ++s) {
        const double jitter = 0.02 * (s - 3);
        const std::string thr = noise.rfind("type", 0) == 0 ? "strict" : "mean";
        out << task << ",dsp,25,25," << noise << "," << thr << ",online," << s << "," << dsp + jitter << ",ok,20,h,x\n";
        out << task << ",dp,25,25," << noise << ",none,none," << s << "," << dp + jitter << ",ok,20,h,x\n";
      }
    }
  file_format::write_sealed(dir + "/results.csv", "results", out.str());
  return dir;
}

TEST(ReportClaims, GainsAreRelativeAndJudgedBothWays) {
  // DSP 0.655 vs Perturbed 0.5 is +31 % relative (0.155 absolute points): reproduced.
  auto claims = paper_claims(read_results(write_noise_grid("claims_rel", 0.655, 0.5) + "/results.csv"), {}, 1, 2000);
  EXPECT_EQ(find_claim(claims, "+31 %").verdict, "reproduced") << find_claim(claims, "+31 %").evidence;
  EXPECT_EQ(find_claim(claims, "consistently").verdict, "reproduced") << find_claim(claims, "consistently").evidence;
  // +28 % claimed, +31 % measured with a tight CI: the claim's figure is excluded.
  EXPECT_EQ(find_claim(claims, "+28 %").verdict, "not reproduced") << find_claim(claims, "+28 %").evidence;
  EXPECT_NE(find_claim(claims, "+28 %").evidence.find("larger than claimed"), std::string::npos);
  // No gain at all.
  claims = paper_claims(read_results(write_noise_grid("claims_none", 0.5, 0.5) + "/results.csv"), {}, 1, 2000);
  EXPECT_EQ(find_claim(claims, "+31 %").verdict, "not reproduced");
  EXPECT_NE(find_claim(claims, "+31 %").evidence.find("smaller than claimed"), std::string::npos);
  EXPECT_EQ(find_claim(claims, "consistently").verdict, "inconclusive") << find_claim(claims, "consistently").evidence;
  // Perturbed better everywhere.
  claims = paper_claims(read_results(write_noise_grid("claims_worse", 0.3, 0.6) + "/results.csv"), {}, 1, 2000);
  EXPECT_EQ(find_claim(claims, "consistently").verdict, "not reproduced");
}

TEST(ReportClaims, WholeTaskSetVerdictsFollowTheRuns) {
  const std::string dir = testing::fresh_dir("claims_full");
  testing::write_fake_results(dir, testing::plausible, 5, testing::kManipulationTasks);
  const auto results = read_results(dir + "/results.csv");
  const auto logs = read_filter_logs(CellStore(dir), results);
  const auto claims = paper_claims(results, logs, 1, 1000);
  ASSERT_EQ(claims.size(), 8u);
  EXPECT_EQ(find_claim(claims, "outperforms the baselines").verdict, "reproduced");  // DSP ≈ 0.8 vs BC ≈ 0.7 at 100
  EXPECT_EQ(find_claim(claims, "Online filtering").verdict, "reproduced");          // online beats offline by 0.1
  EXPECT_EQ(find_claim(claims, "saturates").verdict, "reproduced");                 // flat past 75 in the fake set
  EXPECT_EQ(find_claim(claims, "recall and accuracy").verdict, "reproduced");       // the fake logs rise
  const std::string worse = testing::fresh_dir("claims_full_worse");
  testing::write_fake_results(worse, [](const testing::FakeRow& r) { return r.method == "dsp" ? 0.1 : 0.9; }, 5,
                              testing::kManipulationTasks);
  const auto w = paper_claims(read_results(worse + "/results.csv"), {}, 1, 1000);
  EXPECT_EQ(find_claim(w, "outperforms the baselines").verdict, "not reproduced");
  EXPECT_EQ(find_claim(w, "recall and accuracy").verdict, "inconclusive: 0 of 3 tasks run");  // no logs given
}

TEST(ReportClaims, BiPegTransferGainIsAgainstThePapersDex) {
  const std::string dir = testing::fresh_dir("claims_bipeg");
  std::ostringstream out;
  out << testing::kResultsHeader;
  for (int s = 1; s <= 5; ++s)
    out << "BiPegTransfer,dsp,100,0,none,mean,online," << s << "," << 0.78 + 0.02 * s << ",ok,50,h,x\n";
  file_format::write_sealed(dir + "/results.csv", "results", out.str());
  std::map<std::string, PaperValue> reported = {{reported_key("baselines", "BiPegTransfer", "DEX"), {"0.18", "0.14"}}};
  const auto claims = paper_claims(read_results(dir + "/results.csv"), {}, 1, 2000, reported);
  const ClaimCheck& c = find_claim(claims, "+355 %");
  EXPECT_EQ(c.verdict, "reproduced") << c.evidence;  // IQM 0.84 / 0.18 − 1 = +367 %, CI covers +355 %
  EXPECT_NE(c.evidence.find("against DEX 0.18"), std::string::npos) << c.evidence;
  EXPECT_EQ(find_claim(paper_claims(read_results(dir + "/results.csv"), {}, 1, 500), "+355 %").verdict, "inconclusive");
}

TEST(ReportClaims, PaperGainsAreExplainedNotListedAsUnexplained) {
  const std::string path = testing::reported_csv_path();
  if (!file_exists(path)) GTEST_SKIP() << "no " << path;
  const auto list = paper_inconsistencies(read_reported(path));
  ASSERT_GE(list.size(), 5u);
  EXPECT_NE(list[0].find("noise_types prints 0.96"), std::string::npos) << list[0];
  EXPECT_NE(list[1].find("GauzeRetrieve"), std::string::npos) << list[1];
  std::string all;
  for (const auto& s : list) all += s + "\n";
  EXPECT_NE(all.find("pooled over its 18 cells gives +30.8 %"), std::string::npos) << all;
  EXPECT_NE(all.find("the text's figure is the pooled one"), std::string::npos) << all;
  EXPECT_NE(all.find("averaged over 6 tasks +27.8 %; the text's figure is the per-task average"), std::string::npos) << all;
  EXPECT_NE(all.find("DSP 0.82 / DEX 0.18 − 1 = +355.6 %"), std::string::npos) << all;
  EXPECT_EQ(all.find("does not say how its figure was computed"), std::string::npos) << all;
}

}  // namespace
}  // namespace dspbench::report
