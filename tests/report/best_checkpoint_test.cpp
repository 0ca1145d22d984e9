// The best checkpoint beside each cell's final value: read from the curves, aggregated over the
// same runs as the final value, and shown on the page (the HTML only).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "report/curves.hpp"
#include "report/page.hpp"
#include "tests/report/diagnosis_fixtures.hpp"

namespace dspbench::report {
namespace {

TEST(BestCheckpoint, IsEachRunsHighestCheckpointFinalIncluded) {
  const std::string dir = testing::fresh_dir("best_checkpoints");
  testing::write_diagnosed_results(dir);
  const auto rows = read_results(dir + "/results.csv");
  const auto best = best_checkpoints(CellStore(dir), rows);
  ASSERT_EQ(best.size(), 3u);  // the DSP rows; DP has no curves
  for (const auto& r : rows) {
    if (r.method != "dsp") continue;
    EXPECT_NEAR(best.at(r.config_hash), 0.7 + 0.1 * static_cast<double>(r.seed), 1e-9) << r.seed;
  }
  // A final value above every checkpoint is the best one.
  testing::write_fake_curve(dir, rows[1].config_hash, {{10, 0.0}});
  EXPECT_DOUBLE_EQ(best_checkpoints(CellStore(dir), rows).at(rows[1].config_hash), rows[1].success_rate);
}

TEST(BestCheckpoint, StandsBesideTheFinalValueOnThePage) {
  const std::string dir = testing::fresh_dir("page_best");
  testing::write_diagnosed_results(dir);
  ReportOptions o;
  o.reps = 200;
  o.gnuplot = "";
  const ReportFiles r = write_report(dir, "", testing::paper_layout(), o);
  const std::string html = read_file(r.page);
  // noise_types, NeedlePick, Gaussian DSP: final 0.5, 0.6, 0.7 (IQM of 3 = mean 0.60), best 0.8, 0.9, 1.0.
  const std::string best = "<small class=\"best\" title=\"IQM of each run's best checkpoint, not the verdict\">best 0.90</small>";
  const size_t at = html.find(best);
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(html.rfind("<td><b>0.60</b> <small>[", at), std::string::npos);
  EXPECT_EQ(html.find("best 0.40"), std::string::npos);  // Perturbed has no curves
  EXPECT_NE(html.find("Each cell's value is its runs' final policy: that is the verdict."), std::string::npos);
  EXPECT_NE(html.find("the paper does not state its rule"), std::string::npos);
  // The CSV and LaTeX tables are unchanged: no best column.
  const std::string csv =
      file_format::read_sealed(std::filesystem::path(r.page).parent_path().string() + "/tables/noise_types.csv", "table");
  EXPECT_EQ(csv.find("best"), std::string::npos);
}

TEST(BestCheckpoint, AggregatesTheSameRunsAsTheFinalValue) {
  TableSpec spec;
  spec.name = "t";
  TableCell cell;
  cell.setting = "(25,25) gaussian", cell.method_label = "DSP", cell.task = "NeedlePick", cell.method = "dsp";
  cell.noise = "gaussian", cell.clean = 25, cell.perturbed = 25;
  spec.cells = {cell};
  std::vector<ResultRecord> rows;
  std::map<std::string, double> best;
  for (int s = 1; s <= 5; ++s) {
    ResultRecord r;
    r.task = "NeedlePick", r.method = "dsp", r.noise = "gaussian", r.threshold = "mean", r.mode = "online", r.status = "ok";
    r.clean = 25, r.perturbed = 25, r.seed = static_cast<uint64_t>(s), r.config_hash = "h" + std::to_string(s);
    r.success_rate = 0.1 * s;
    best[r.config_hash] = 0.2 * s;
    rows.push_back(r);
  }
  // IQM of 5: the middle three. Final 0.2, 0.3, 0.4; best 0.4, 0.6, 0.8.
  auto cell_of = [&](const std::map<std::string, double>& b) { return aggregate_table(spec, rows, {}, 1, 100, b).at(0); };
  EXPECT_NEAR(cell_of(best).iqm, 0.3, 1e-12);
  EXPECT_NEAR(cell_of(best).best_checkpoint, 0.6, 1e-12);
  EXPECT_TRUE(std::isnan(cell_of({}).best_checkpoint));
  // An ok run without a curve: no best for the cell (it would rest on other runs than the final value).
  auto partial = best;
  partial.erase("h3");
  EXPECT_TRUE(std::isnan(cell_of(partial).best_checkpoint));
  // A failed run counts as 0, as in the final value.
  rows[4].status = "failed";
  rows[4].success_rate = 0;
  partial = best;
  partial.erase("h5");
  EXPECT_NEAR(cell_of(partial).best_checkpoint, 0.4, 1e-12);  // 0, 0.2, 0.4, 0.6, 0.8 → 0.2, 0.4, 0.6
}

}  // namespace
}  // namespace dspbench::report
