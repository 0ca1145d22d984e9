#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/rng.hpp"
#include "baselines/sections.hpp"

namespace dspbench {
std::unique_ptr<Method> make_dp_method();          // baselines/dp_method.cpp
std::unique_ptr<Method> make_clean_only_method();  // baselines/filter_bounds.cpp
std::unique_ptr<Method> make_oracle_method();
namespace {

// `rows` transitions with random inputs and actions; every third row of D̃ is labelled perturbed.
Dataset random_set(int rows, bool from_perturbed, Rng& rng) {
  Dataset d;
  d.inputs.resize(rows, 3);
  d.actions.resize(rows, 2);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < 3; ++j) d.inputs(i, j) = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (int j = 0; j < 2; ++j) d.actions(i, j) = static_cast<float>(rng.uniform(-1.0, 1.0));
    d.perturbed.push_back(from_perturbed && i % 3 == 0 ? 1 : 0);
    d.from_perturbed.push_back(from_perturbed ? 1 : 0);
    d.episode.push_back(0);
  }
  d.episodes = 1;
  return d;
}

Profile tiny() {
  Profile p = load_profile("smoke");
  p.set_option(baselines::dp_section(), "steps", 12);
  return p;
}

std::string option(const TrainOutcome& o, const std::string& key) {
  for (const auto& [k, v] : o.options)
    if (k == key) return v;
  return "(none)";
}

float final_loss(Method& m, const Dataset& clean, const Dataset& perturbed, TrainOutcome& outcome) {
  Rng rng(7);
  m.train(clean, perturbed, tiny(), TrainOptions{}, rng, outcome);
  return static_cast<float>(outcome.final_loss);
}

TEST(FilterBounds, CleanOnlyIsDpOnTheCleanSetAlone) {
  Rng data(1);
  const Dataset clean = random_set(40, false, data), perturbed = random_set(30, true, data);
  TrainOutcome bound, reference;
  const float a = final_loss(*make_clean_only_method(), clean, perturbed, bound);
  const float b = final_loss(*make_dp_method(), clean, Dataset{}, reference);
  EXPECT_EQ(a, b);  // bit-identical: the same network, streams and data
  EXPECT_EQ(option(bound, "bound.kept"), "D only; D~ (30 transitions) unused");
}

TEST(FilterBounds, TheOracleDropsExactlyTheLabelledTransitions) {
  Rng data(2);
  const Dataset clean = random_set(40, false, data), perturbed = random_set(30, true, data);
  std::vector<uint8_t> keep(perturbed.size());
  for (int i = 0; i < perturbed.size(); ++i) keep[i] = perturbed.perturbed[i] ? 0 : 1;
  TrainOutcome bound, reference;
  const float a = final_loss(*make_oracle_method(), clean, perturbed, bound);
  const float b = final_loss(*make_dp_method(), clean, perturbed.select(keep), reference);
  EXPECT_EQ(a, b);
  EXPECT_EQ(option(bound, "bound.kept"), "D and the unlabelled transitions of D~ (20 of 30)");
}

TEST(FilterBounds, CleanOnlyNeedsCleanData) {
  Rng data(3), rng(1);
  TrainOutcome outcome;
  try {
    make_clean_only_method()->train(Dataset{}, random_set(5, true, data), tiny(), TrainOptions{}, rng, outcome);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "clean_only: --clean must be positive (it trains on the clean set D alone)");
  }
}

}  // namespace
}  // namespace dspbench
