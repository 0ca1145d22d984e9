// Two demonstration sets compared field by field, for tests of what the sweep shares.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "data/demonstrations.hpp"

namespace dspbench::test_support {

// Every field of two demonstration sets, the per-episode records included.
inline void expect_same_demos(const DemoSet& a, const DemoSet& b, const std::string& what) {
  for (const auto& [x, y, name] : {std::tuple{&a.clean, &b.clean, "D"}, std::tuple{&a.perturbed, &b.perturbed, "D~"}}) {
    EXPECT_EQ(x->inputs.rows(), y->inputs.rows()) << what << " " << name;
    EXPECT_EQ(x->inputs.cols(), y->inputs.cols()) << what << " " << name;
    EXPECT_EQ(x->actions.cols(), y->actions.cols()) << what << " " << name;
    EXPECT_TRUE(x->inputs == y->inputs) << what << " " << name;
    EXPECT_TRUE(x->actions == y->actions) << what << " " << name;
    EXPECT_EQ(x->perturbed, y->perturbed) << what << " " << name;
    EXPECT_EQ(x->from_perturbed, y->from_perturbed) << what << " " << name;
    EXPECT_EQ(x->episode, y->episode) << what << " " << name;
    EXPECT_EQ(x->episodes, y->episodes) << what << " " << name;
    EXPECT_EQ(x->expert_event, y->expert_event) << what << " " << name;
  }
  EXPECT_EQ(a.clean_attempts, b.clean_attempts) << what;
  EXPECT_EQ(a.non_finite_episodes, b.non_finite_episodes) << what;
  EXPECT_EQ(a.perturbed_success_rate, b.perturbed_success_rate) << what;
  EXPECT_EQ(a.perturbed_attempts, b.perturbed_attempts) << what;
  EXPECT_EQ(a.perturbed_selection, b.perturbed_selection) << what;
  EXPECT_EQ(a.clean_attempt_ends, b.clean_attempt_ends) << what;
  EXPECT_EQ(a.perturbed_final_success, b.perturbed_final_success) << what;
  EXPECT_EQ(a.clean_non_finite_ends, b.clean_non_finite_ends) << what;
  EXPECT_EQ(a.perturbed_attempt_ends, b.perturbed_attempt_ends) << what;
  EXPECT_EQ(a.perturbed_non_finite_ends, b.perturbed_non_finite_ends) << what;
  EXPECT_EQ(a.source, b.source) << what;
}

}  // namespace dspbench::test_support
