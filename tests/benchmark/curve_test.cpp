// Success along training (Profile::eval_every): the checkpoints leave the run unchanged.
#include <gtest/gtest.h>

#include "benchmark/cell.hpp"
#include "baselines/sections.hpp"
#include "core/profile.hpp"
#include "dsp/dsp_section.hpp"

namespace dspbench {
namespace {

Profile tiny(int eval_every) {
  Profile p = load_profile("smoke");
  p.eval_episodes = 2;
  p.set_option(baselines::dp_section(), "steps", 20);
  p.set_option(baselines::bc_section(), "steps", 20);
  p.set_option(dsp::dsp_section(), "stage1_steps", 10);
  p.set_option(dsp::dsp_section(), "stage2_steps", 10);
  p.set_option(dsp::dsp_section(), "filter_log_every", 5);
  p.eval_every = eval_every;
  return p;
}

CellConfig cell(const std::string& method) {
  CellConfig c;
  c.task = "NeedleReach";
  c.method = method;
  c.clean = 2;
  c.perturbed = method == "bc" ? 0 : 2;
  c.noise = c.perturbed ? "gaussian" : "none";
  c.seed = 4;
  return c;
}

TEST(Curves, CheckpointsLeaveTheRunUnchanged) {
  for (const std::string method : {"bc", "dp", "dsp", "oracle"}) {
    const CellRun plain = run_cell(cell(method), tiny(0), 1);
    const CellRun curved = run_cell(cell(method), tiny(5), 1);
    EXPECT_TRUE(plain.curve.empty());
    ASSERT_EQ(curved.curve.size(), 4u) << method;
    // Only columns the method fills: an empty filter column equals another whatever the run did.
    const bool filters = method == "dsp";
    std::vector<std::string> columns = {"success_rate", "successes", "mean_return", "final_loss", "train_steps"};
    if (filters) columns.insert(columns.end(), {"filter_recall", "filter_kept_fraction", "filter_threshold",
                                                "stage2_kept_fraction", "stage2_threshold_mean"});
    for (const std::string& column : columns) {
      EXPECT_NE(plain.row.get(column), "") << method << " " << column;
      EXPECT_EQ(plain.row.get(column), curved.row.get(column)) << method << " " << column;
    }
    EXPECT_EQ(plain.row.get("train_steps"), "20") << method;
    if (!filters) {
      EXPECT_EQ(curved.row.get("filter_recall") + curved.row.get("stage2_kept_fraction"), "") << method;
    }
    // DSP's filter saw the same batches: the same log, window by window.
    ASSERT_EQ(plain.filter_log.size(), curved.filter_log.size()) << method;
    EXPECT_EQ(plain.filter_log.empty(), !filters) << method;
    for (size_t i = 0; i < plain.filter_log.size(); ++i) {
      EXPECT_EQ(plain.filter_log[i].step, curved.filter_log[i].step) << method << " window " << i;
      EXPECT_EQ(plain.filter_log[i].dropped, curved.filter_log[i].dropped) << method << " window " << i;
      EXPECT_EQ(plain.filter_log[i].threshold, curved.filter_log[i].threshold) << method << " window " << i;
    }
    EXPECT_EQ(curved.curve.back().step, 20);
    EXPECT_EQ(std::to_string(curved.curve.back().eval.successes), curved.row.get("successes")) << method;
    EXPECT_EQ(curved.curve.front().step, 5);
    EXPECT_EQ(curved.curve.front().eval.episodes, 2);
  }
}

CurvePoint point(int step, int successes) {
  CurvePoint p;
  p.step = step;
  p.eval.episodes = 10;
  p.eval.successes = successes;
  return p;
}

TEST(Curves, AFlatCurveIsThreeCheckpointsWithinTheTolerancePastHalfTheSchedule) {
  const std::vector<CurvePoint> rising = {point(10, 1), point(20, 5), point(30, 6), point(40, 7)};
  EXPECT_FALSE(curve_is_flat(rising, 0.1, 40));
  EXPECT_TRUE(curve_is_flat(rising, 0.2, 40));
  const std::vector<CurvePoint> zero = {point(10, 0), point(20, 0), point(30, 0)};
  EXPECT_FALSE(curve_is_flat(zero, 0.1, 100));  // 0 early on is not a plateau
  EXPECT_TRUE(curve_is_flat(zero, 0.1, 40));
  EXPECT_FALSE(curve_is_flat({point(30, 0), point(40, 0)}, 0.1, 40));
  CurvePoint failed = point(40, 9);
  failed.eval.non_finite_action_step = 3;  // scored 0
  EXPECT_FALSE(curve_is_flat({point(20, 9), point(30, 9), failed}, 0.1, 40));
}

TEST(Curves, AFlatCurveStopsTrainingAndTheRowSaysSo) {
  Profile p = tiny(5);
  p.set_option(baselines::dp_section(), "steps", 60);
  p.curve_stop_flat = 1.0;  // any three checkpoints are "flat": stops at the first past half (30 steps)
  const CellRun run = run_cell(cell("dp"), p, 1);
  EXPECT_EQ(run.row.get("train_steps"), "35");
  EXPECT_EQ(run.row.get("stopped_early"), "flat curve");
  EXPECT_EQ(run.curve.back().step, 35);
}

TEST(Curves, CurveCsvHasOneRowPerCheckpoint) {
  CurvePoint failed = point(20, 3);
  failed.eval.non_finite_action_step = 7;
  EXPECT_EQ(curve_csv({point(10, 4), failed}),
            "step,episodes,successes,success_rate,mean_return,non_finite_episodes,non_finite_action_step\n"
            "10,10,4,0.4000,0.0000,0,\n20,10,3,0.0000,0.0000,0,7\n");
}

}  // namespace
}  // namespace dspbench
