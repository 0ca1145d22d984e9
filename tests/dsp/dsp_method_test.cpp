#include <gtest/gtest.h>

#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/rng.hpp"
#include "dsp/dsp_section.hpp"

namespace dspbench {
std::unique_ptr<Method> make_dsp_method();  // dsp/dsp_method.cpp (registered in benchmark/methods.cpp)
std::unique_ptr<Method> make_dsp_oracle_method();  // the same file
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
// filter of the clean-too reading keeps nothing. Stage 2 is then skipped (as online mode skips an all-dropped batch) and
// the stage-1 policy is the result, not a failed cell.
TEST(DspMethod, AnOfflineFilterThatKeepsNothingSkipsStage2) {
  Profile profile = load_profile("smoke");
  profile.set_option(dsp::dsp_section(), "stage1_steps", 400);  // enough for stage 1 to predict the constant clean action closely
  profile.set_option(dsp::dsp_section(), "stage2_steps", 30);
  Rng data_rng(11);
  const Dataset clean = constant_actions(96, 0.0f, false, data_rng);
  Dataset perturbed = constant_actions(32, 0.0f, true, data_rng);
  perturbed.actions.row(0).setConstant(1.0f);  // the outlier: far from everything stage 1 saw
  TrainOptions options;
  options.threshold = "strict";
  options.mode = "offline";
  options.filter_clean = true;  // D can be dropped too: only then can the filter keep nothing
  Rng rng(3);
  TrainOutcome outcome;
  auto policy = make_dsp_method()->train(clean, perturbed, profile, options, rng, outcome);
  ASSERT_NE(policy, nullptr);
  EXPECT_FALSE(outcome.diverged);
  EXPECT_EQ(outcome.steps, profile.integer_option(dsp::dsp_section(), "stage1_steps"));  // no stage-2 step
  EXPECT_DOUBLE_EQ(outcome.final_filter.kept_fraction, 0.0);
  EXPECT_LT(outcome.final_filter.threshold, 0.0);
  EXPECT_EQ(outcome.stage2.kept, 0);  // the row's stage2_kept_fraction is 0: the table marks it
  EXPECT_EQ(outcome.stage2.samples, 128);
  bool noted = false;
  for (const auto& [key, value] : outcome.options) noted = noted || (key == "dsp.stage2" && value.find("kept nothing") != std::string::npos);
  EXPECT_TRUE(noted);
  MatRM actions;
  policy->act(clean.inputs.topRows(4), actions, rng);
  EXPECT_EQ(actions.rows(), 4);
  EXPECT_TRUE(actions.allFinite());
}

Profile short_profile() {
  Profile profile = load_profile("smoke");
  profile.set_option(dsp::dsp_section(), "stage1_steps", 60);
  profile.set_option(dsp::dsp_section(), "stage2_steps", 20);
  profile.set_option(dsp::dsp_section(), "filter_log_every", 10);
  return profile;
}

bool has_option(const TrainOutcome& outcome, const std::string& key, const std::string& part) {
  for (const auto& [k, v] : outcome.options)
    if (k == key && v.find(part) != std::string::npos) return true;
  return false;
}

// The default reads the paper literally: γ comes from the whole mixed batch, and only samples of
// D̃ can leave the loss. Here every D̃ action is far off, so γ = μ̂ sits between the two sets.
TEST(DspMethod, OnlineDropsOnlySamplesOfThePerturbedSet) {
  const Profile profile = short_profile();
  Rng data_rng(5);
  const Dataset clean = constant_actions(96, 0.0f, false, data_rng);
  const Dataset perturbed = constant_actions(96, 0.9f, true, data_rng);
  TrainOptions options;  // defaults: mean, online, filter_clean false
  ASSERT_FALSE(options.filter_clean);
  Rng rng(3);
  TrainOutcome outcome;
  make_dsp_method()->train(clean, perturbed, profile, options, rng, outcome);
  ASSERT_FALSE(outcome.diverged);
  const Stage2Summary& s = outcome.stage2;
  EXPECT_EQ(s.samples, long(profile.integer_option(dsp::dsp_section(), "stage2_steps")) * profile.batch_size);
  EXPECT_EQ(s.samples - s.perturbed_set, s.kept - s.perturbed_set_kept) << "a sample of D was dropped";
  EXPECT_LT(s.perturbed_set_kept, s.perturbed_set) << "the filter dropped nothing of D̃";
  EXPECT_EQ(s.threshold_count, profile.integer_option(dsp::dsp_section(), "stage2_steps"));
  ASSERT_EQ(outcome.filter_log.size(), 2u);
  for (const auto& w : outcome.filter_log) {
    EXPECT_EQ(w.clean_set_scored, 0);
    EXPECT_EQ(w.seen, w.perturbed_seen) << "the window counts only D̃ (every D̃ row is labelled perturbed here)";
  }
  EXPECT_TRUE(has_option(outcome, "dsp.filtered_set", "D~ only"));
  EXPECT_TRUE(has_option(outcome, "dsp.gamma_over", "the whole mixed batch"));

  // The clean-too reading drops samples of D as well, and its log says it scored them.
  options.filter_clean = true;
  Rng rng2(3);
  TrainOutcome both;
  make_dsp_method()->train(clean, perturbed, profile, options, rng2, both);
  long clean_scored = 0;
  for (const auto& w : both.filter_log) clean_scored += w.clean_set_scored;
  EXPECT_GT(clean_scored, 0);
  EXPECT_TRUE(has_option(both, "dsp.filtered_set", "D and D~"));
}

// With no D̃ there is nothing to filter: stage 2 continues on D for its steps, with no scoring pass
// and no filter log, and the options say so (clean-only cells of the baselines and demo_counts tables).
TEST(DspMethod, ACleanOnlyCellFiltersNothing) {
  const Profile profile = short_profile();
  Rng data_rng(6);
  const Dataset clean = constant_actions(64, 0.3f, false, data_rng);
  for (const std::string mode : {"online", "offline"}) {
    TrainOptions options;
    options.mode = mode;
    options.threshold = "strict";
    Rng rng(4);
    TrainOutcome outcome;
    make_dsp_method()->train(clean, Dataset{}, profile, options, rng, outcome);
    EXPECT_EQ(outcome.steps, profile.integer_option(dsp::dsp_section(), "stage1_steps") + profile.integer_option(dsp::dsp_section(), "stage2_steps")) << mode;
    EXPECT_TRUE(outcome.filter_log.empty()) << mode;
    EXPECT_EQ(outcome.stage2.kept, outcome.stage2.samples) << mode;
    EXPECT_EQ(outcome.stage2.perturbed_set, 0) << mode;
    EXPECT_TRUE(has_option(outcome, "dsp.stage2", "no perturbed set to filter")) << mode;
  }
}

// Offline scores D̃ once with the frozen stage-1 policy; D is never scored, and with μ̂ − σ̂ below
// zero all of D̃ goes while stage 2 still trains on D.
TEST(DspMethod, OfflineScoresOnlyThePerturbedSet) {
  const Profile profile = short_profile();
  Rng data_rng(7);
  const Dataset clean = constant_actions(80, 0.0f, false, data_rng);
  Dataset perturbed = constant_actions(40, 0.0f, true, data_rng);
  perturbed.actions.row(0).setConstant(1.0f);
  TrainOptions options;
  options.mode = "offline";
  options.threshold = "strict";
  Rng rng(3);
  TrainOutcome outcome;
  make_dsp_method()->train(clean, perturbed, profile, options, rng, outcome);
  ASSERT_EQ(outcome.filter_log.size(), 1u);
  const FilterMetrics& pass = outcome.filter_log[0];
  EXPECT_EQ(pass.seen, 40);
  EXPECT_EQ(pass.clean_set_scored, 0);
  EXPECT_EQ(outcome.steps, profile.integer_option(dsp::dsp_section(), "stage1_steps") + profile.integer_option(dsp::dsp_section(), "stage2_steps"));
  EXPECT_EQ(outcome.stage2.samples, 120);
  EXPECT_EQ(outcome.stage2.kept - outcome.stage2.perturbed_set_kept, 80);  // all of D
  EXPECT_TRUE(has_option(outcome, "dsp.gamma_over", "D~, scored once"));
}

// dsp_oracle's stage 2 leaves out exactly the samples of D̃ labelled perturbed: D's samples and
// D̃'s unlabelled ones are all kept, and with no labels nothing is dropped.
TEST(DspMethod, TheOracleFilterDropsExactlyTheLabelledSamplesOfThePerturbedSet) {
  Profile profile = load_profile("smoke");
  profile.set_option(dsp::dsp_section(), "stage1_steps", 5);
  profile.set_option(dsp::dsp_section(), "stage2_steps", 20);
  Rng data_rng(5);
  const Dataset clean = constant_actions(64, 0.0f, false, data_rng);
  Dataset perturbed = constant_actions(64, 0.5f, true, data_rng);
  for (int i = 0; i < 32; ++i) perturbed.perturbed[i] = 0;  // the first half of D̃ is not labelled perturbed
  for (const bool labelled : {true, false}) {
    Dataset d_tilde = perturbed;
    if (!labelled) d_tilde.perturbed.assign(64, 0);
    Rng rng(9);
    TrainOutcome outcome;
    auto policy = make_dsp_oracle_method()->train(clean, d_tilde, profile, TrainOptions{}, rng, outcome);
    ASSERT_NE(policy, nullptr);
    EXPECT_EQ(outcome.steps, 25);
    const Stage2Summary& s2 = outcome.stage2;
    EXPECT_EQ(s2.samples, 20L * profile.batch_size);
    EXPECT_EQ(s2.samples - s2.kept, s2.perturbed_set - s2.perturbed_set_kept) << "only D~'s samples are dropped";
    if (labelled) {
      EXPECT_GT(s2.perturbed_set_kept, 0);                  // D~'s unlabelled half stays
      EXPECT_LT(s2.perturbed_set_kept, s2.perturbed_set);   // its labelled half leaves
    } else {
      EXPECT_EQ(s2.kept, s2.samples);
    }
  }
}

// The readings of δ (issue 29). D̃'s perturbed samples differ from the clean action only on the jaw
// dimension (5 here): the paper's δ over every dimension finds them, δ without the jaw cannot;
// the median over K samples and the deterministic DDIM sample score them too. Each reading is
// named in the row's options, and every DSP run leaves a diagnosis beside its row.
TEST(DspMethod, TheReadingsOfTheErrorScoreWhatTheyClaim) {
  Rng data_rng(21);
  const Dataset clean = constant_actions(96, 0.0f, false, data_rng);
  Dataset perturbed = constant_actions(96, 0.0f, true, data_rng);
  for (int i = 0; i < 96; ++i) {
    perturbed.perturbed[i] = i % 3 == 0;
    if (perturbed.perturbed[i]) perturbed.actions(i, 5) = 1.0f;  // a wrong jaw only
  }
  TrainOptions options;
  options.mode = "offline";
  options.jaw_dims = {5};
  options.horizon = 96;
  auto run = [&](const std::string& error, int samples, const std::string& sampler) {
    Profile profile = load_profile("smoke");
    profile.set_option(dsp::dsp_section(), "stage1_steps", 400);
    profile.set_option(dsp::dsp_section(), "stage2_steps", 5);
    profile.set_choice(dsp::dsp_section(), "error", error);
    profile.set_option(dsp::dsp_section(), "error_samples", samples);
    profile.set_choice(dsp::dsp_section(), "score_sampler", sampler);
    Rng rng(3);
    TrainOutcome outcome;
    make_dsp_method()->train(clean, perturbed, profile, options, rng, outcome);
    EXPECT_FALSE(outcome.diverged);
    return outcome;
  };
  const TrainOutcome all = run("all", 1, "ddpm");
  const TrainOutcome no_jaw = run("no_jaw", 1, "ddpm");
  const TrainOutcome median = run("all", 3, "ddpm");
  const TrainOutcome ddim = run("all", 1, "ddim");
  EXPECT_GT(all.final_filter.recall, 0.9);
  EXPECT_LT(no_jaw.final_filter.recall, 0.6);  // blind to the jaw: about as good as chance
  EXPECT_GT(median.final_filter.recall, 0.9);
  EXPECT_GT(ddim.final_filter.recall, 0.9);
  EXPECT_TRUE(has_option(all, "dsp.error", "squared L2 in normalised action units; sampled by DDPM"));
  EXPECT_TRUE(has_option(no_jaw, "dsp.error", "without the jaw dimension(s) 5"));
  EXPECT_TRUE(has_option(median, "dsp.error", "the median over 3 policy samples"));
  EXPECT_TRUE(has_option(ddim, "dsp.error", "sampled by DDIM (eta = 0) from x_T = 0, deterministic"));
  for (const TrainOutcome* o : {&all, &no_jaw, &median, &ddim}) {
    ASSERT_EQ(o->logs.size(), 1u);
    EXPECT_EQ(o->logs[0].suffix, ".diagnosis.csv");
    EXPECT_EQ(o->logs[0].kind, "filter_diagnosis");
    EXPECT_NE(o->logs[0].body.find("0,summary,auroc,"), std::string::npos);  // the offline pass is window 0
  }
  // Each dimension divided by its variance on D: D's jaw never varies here, so it weighs 0.
  const TrainOutcome spread = run("spread", 1, "ddpm");
  EXPECT_TRUE(has_option(spread, "dsp.error", "each dimension divided by its variance on D"));
  EXPECT_LT(spread.final_filter.recall, 0.6);
}

// The normaliser fitted on D alone (the other reading of "stage 1 using only clean data"): stage
// 1 then does not see D̃ at all, so it is the same whatever D̃ is, and the row says so.
TEST(DspMethod, AStage1NormaliserFittedOnTheCleanSetMakesStage1IndependentOfTheNoise) {
  Rng data_rng(22);
  const Dataset clean = constant_actions(64, 0.2f, false, data_rng);
  const Dataset small_noise = constant_actions(32, 0.3f, true, data_rng);
  const Dataset large_noise = constant_actions(32, -0.9f, true, data_rng);
  auto stage1 = [&](const std::string& normalizer, const Dataset& d_tilde) {
    Profile profile = load_profile("smoke");
    profile.set_option(dsp::dsp_section(), "stage1_steps", 30);
    profile.set_option(dsp::dsp_section(), "stage2_steps", 1);
    profile.set_choice(dsp::dsp_section(), "normalizer", normalizer);
    Rng rng(5);
    TrainOutcome outcome;
    auto policy = make_dsp_method()->train(clean, d_tilde, profile, TrainOptions{}, rng, outcome);
    MatRM actions;
    Rng act_rng(7);
    policy->act(clean.inputs.topRows(8), actions, act_rng);
    return std::make_pair(actions, outcome);
  };
  const auto [clean_a, clean_outcome] = stage1("clean", small_noise);
  const auto [clean_b, unused_b] = stage1("clean", large_noise);
  const auto [mix_a, mix_outcome] = stage1("mix", small_noise);
  const auto [mix_b, unused_d] = stage1("mix", large_noise);
  // One stage-2 step moves the weights a little; the stage-1 policies differ by D̃ only under "mix".
  EXPECT_LT((clean_a - clean_b).cwiseAbs().maxCoeff(), 0.05f);
  EXPECT_GT((mix_a - mix_b).cwiseAbs().maxCoeff(), 0.05f);
  EXPECT_TRUE(has_option(clean_outcome, "dsp.normalizer", "fitted on D (stage 1's data)"));
  EXPECT_TRUE(has_option(mix_outcome, "dsp.normalizer", "fitted on D and D~ before stage 1"));
}

}  // namespace
}  // namespace dspbench
