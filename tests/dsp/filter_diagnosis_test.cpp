#include "dsp/filter_diagnosis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/dataset.hpp"

namespace dspbench::dsp {
namespace {

// The rows of a diagnosis as (step|section|key) → value.
std::map<std::string, std::string> rows_of(const std::string& csv) {
  std::map<std::string, std::string> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line + "\n", FilterDiagnosis::kHeader);
  while (std::getline(in, line)) {
    const size_t a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    out[line.substr(0, a) + "|" + line.substr(a + 1, b - a - 1) + "|" + line.substr(b + 1, c - b - 1)] = line.substr(c + 1);
  }
  return out;
}

double value(const std::map<std::string, std::string>& rows, const std::string& key) {
  const auto it = rows.find(key);
  EXPECT_NE(it, rows.end()) << key;
  return it == rows.end() || it->second.empty() ? NAN : std::stod(it->second);
}

TEST(FilterDiagnosis, AurocAndAveragePrecisionOfKnownRankings) {
  // Perfect separation, perfect inversion, and a tie that counts one half.
  EXPECT_DOUBLE_EQ(auroc({0.1f, 0.2f, 0.8f, 0.9f}, {0, 0, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(auroc({0.9f, 0.8f, 0.2f, 0.1f}, {0, 0, 1, 1}), 0.0);
  EXPECT_DOUBLE_EQ(auroc({0.5f, 0.5f}, {0, 1}), 0.5);
  // One negative (0.8) above one of the two positives (0.7): 3 of the 4 pairs are ordered right.
  EXPECT_DOUBLE_EQ(auroc({0.9f, 0.7f, 0.8f, 0.1f}, {1, 1, 0, 0}), 0.75);
  EXPECT_DOUBLE_EQ(average_precision({0.1f, 0.2f, 0.8f, 0.9f}, {0, 0, 1, 1}), 1.0);
  // Ranked 0.9 (+), 0.8 (−), 0.7 (+): precision 1 at the first positive, 2/3 at the second.
  EXPECT_DOUBLE_EQ(average_precision({0.9f, 0.7f, 0.8f, 0.1f}, {1, 1, 0, 0}), (1.0 + 2.0 / 3.0) / 2);
  EXPECT_TRUE(std::isnan(auroc({0.1f, 0.2f}, {0, 0})));
  EXPECT_TRUE(std::isnan(average_precision({0.1f, 0.2f}, {1, 1})));
}

TEST(FilterDiagnosis, AWindowSaysWhatTheThresholdAndTheBestCutReach) {
  FilterDiagnosis d;
  d.start(2, 5);
  const float err_jaw[2] = {0.0f, 1.0f}, err_pos[2] = {0.1f, 0.0f};
  // D̃: perturbed samples at δ 0.5 and 0.6, clean ones at 0.01, 0.02 and one at 0.9 (a jaw change
  // at step 3, which γ = 0.3 drops). D: two samples, not droppable.
  const auto add = [&](double delta, bool perturbed, bool from_d, bool dropped, int step, uint8_t event, const float* e) {
    d.add({delta, !from_d, dropped, from_d, perturbed, step, event, e});
  };
  add(0.5, true, false, true, 1, 0, err_pos);
  add(0.6, true, false, true, 2, 0, err_pos);
  add(0.01, false, false, false, 0, 0, err_pos);
  add(0.02, false, false, false, 1, kWaypointSwitch, err_pos);
  add(0.9, false, false, true, 3, kJawChange | kWaypointSwitch, err_jaw);
  add(0.03, false, true, false, 0, 0, err_pos);
  add(0.04, false, true, false, 1, 0, err_pos);
  d.add_threshold(0.3);
  d.close(500);
  const auto rows = rows_of(d.csv());
  EXPECT_EQ(value(rows, "500|summary|n_droppable"), 5);
  EXPECT_EQ(value(rows, "500|summary|n_perturbed"), 2);
  EXPECT_DOUBLE_EQ(value(rows, "500|summary|gamma_mean"), 0.3);
  EXPECT_DOUBLE_EQ(value(rows, "500|summary|gamma_recall"), 1.0);
  EXPECT_NEAR(value(rows, "500|summary|gamma_precision"), 2.0 / 3.0, 1e-5);
  // Pairs (perturbed, clean): 0.5 and 0.6 beat 0.01 and 0.02, lose to 0.9: 4 of 6.
  EXPECT_NEAR(value(rows, "500|summary|auroc"), 4.0 / 6.0, 1e-5);
  // No cut separates the clean 0.9 from the noise: the best by F1 and by accuracy both drop 0.5,
  // 0.6 and 0.9 (F1 0.8, accuracy 4/5), which is what γ = 0.3 did.
  EXPECT_NEAR(value(rows, "500|summary|best_f1_recall"), 1.0, 1e-9);
  EXPECT_NEAR(value(rows, "500|summary|best_f1_precision"), 2.0 / 3.0, 1e-5);
  EXPECT_NEAR(value(rows, "500|summary|best_accuracy_accuracy"), 0.8, 1e-9);
  EXPECT_EQ(value(rows, "500|delta.D|n"), 2);
  EXPECT_NEAR(value(rows, "500|delta.Dtilde_clean|q50"), 0.02, 1e-7);
  EXPECT_NEAR(value(rows, "500|delta.Dtilde_perturbed|mean"), 0.55, 1e-6);
  // log10 0.5 = −0.30 lies in the bin from −0.5; log10 0.6 and log10 0.9 in the one from −0.25.
  EXPECT_EQ(value(rows, "500|hist.Dtilde_perturbed|-0.5"), 1);
  EXPECT_EQ(value(rows, "500|hist.Dtilde_perturbed|-0.25"), 1);
  EXPECT_EQ(value(rows, "500|hist.Dtilde_clean|-0.25"), 1);
  // The clean D̃ samples by step, event and dimension, scored and dropped.
  EXPECT_EQ(value(rows, "500|clean_scored.by_step|1"), 1);
  EXPECT_EQ(value(rows, "500|clean_dropped.by_step|3"), 1);
  EXPECT_EQ(value(rows, "500|clean_dropped.by_step|0"), 0);
  EXPECT_EQ(value(rows, "500|clean_scored.by_event|waypoint_switch"), 1);
  EXPECT_EQ(value(rows, "500|clean_dropped.by_event|jaw_change"), 1);  // a jaw change counts as one, switch or not
  EXPECT_EQ(value(rows, "500|clean_dropped.by_event|neither"), 0);
  EXPECT_DOUBLE_EQ(value(rows, "500|clean_dropped.by_dim|1"), 1.0);  // all of the dropped one's error is the jaw's
  EXPECT_NEAR(value(rows, "500|clean_scored.by_dim|0"), 0.2 / 1.2, 1e-6);
  // A closed window starts the next one empty.
  d.close(1000);
  EXPECT_EQ(value(rows_of(d.csv()), "1000|summary|n_droppable"), 0);
  EXPECT_EQ(rows_of(d.csv()).at("1000|summary|auroc"), "");
}

}  // namespace
}  // namespace dspbench::dsp
