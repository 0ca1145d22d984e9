#include <gtest/gtest.h>

#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/rng.hpp"

namespace dspbench {
std::unique_ptr<Method> make_dsp_method();  // dsp/dsp_method.cpp (registered in benchmark/methods.cpp)
namespace {

// `rows` transitions of one episode with inputs in [-1, 1] and the given constant action.
Dataset constant_actions(int rows, float action, bool from_perturbed, Rng& rng) {
  Dataset d;
  d.inputs.resize(rows, 4);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < 4; ++j) d.inputs(i, j) = static_cast<float>(rng.uniform(-1.0, 1.0));
  d.actions = MatRM::Constant(rows, 6, action);
  d.perturbed.assign(rows, from_perturbed ? 1 : 0);
  d.from_perturbed.assign(rows, from_perturbed ? 1 : 0);
  d.episode.assign(rows, 0);
  d.episodes = 1;
  return d;
}

// One far outlier makes the errors heavy-tailed, so μ̂ − σ̂ lies below every error: the offline
// filter keeps nothing. Stage 2 is then skipped (as online mode skips an all-dropped batch) and
// the stage-1 policy is the result, not a failed cell.
TEST(DspMethod, AnOfflineFilterThatKeepsNothingSkipsStage2) {
  Profile profile = load_profile("smoke");
  profile.dsp_stage1_steps = 400;  // enough for stage 1 to predict the constant clean action closely
  profile.dsp_stage2_steps = 30;
  Rng data_rng(11);
  const Dataset clean = constant_actions(96, 0.0f, false, data_rng);
  Dataset perturbed = constant_actions(32, 0.0f, true, data_rng);
  perturbed.actions.row(0).setConstant(1.0f);  // the outlier: far from everything stage 1 saw
  TrainOptions options;
  options.threshold = "strict";
  options.mode = "offline";
  Rng rng(3);
  TrainOutcome outcome;
  auto policy = make_dsp_method()->train(clean, perturbed, profile, options, rng, outcome);
  ASSERT_NE(policy, nullptr);
  EXPECT_FALSE(outcome.diverged);
  EXPECT_EQ(outcome.steps, profile.dsp_stage1_steps);  // no stage-2 step
  EXPECT_DOUBLE_EQ(outcome.final_filter.kept_fraction, 0.0);
  EXPECT_LT(outcome.final_filter.threshold, 0.0);
  bool noted = false;
  for (const auto& [key, value] : outcome.options) noted = noted || (key == "dsp.stage2" && value.find("kept nothing") != std::string::npos);
  EXPECT_TRUE(noted);
  MatRM actions;
  policy->act(clean.inputs.topRows(4), actions, rng);
  EXPECT_EQ(actions.rows(), 4);
  EXPECT_TRUE(actions.allFinite());
}

}  // namespace
}  // namespace dspbench
