#include "data/action_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace dspbench {
namespace {

// Collects the added values of many perturbations of a zero action.
struct NoiseSample {
  double applied_share = 0, mean = 0, variance = 0;
};

NoiseSample sample_noise(const std::string& name, int draws) {
  const ActionNoise noise = make_action_noise(name);
  Rng rng(11);
  long applied = 0, total = 0;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < draws; ++i) {
    VecD a = VecD::Zero(5);
    noise.perturb(a, rng);
    for (int j = 0; j < 5; ++j) {
      ++total;
      if (a[j] != 0.0) {
        ++applied;
        sum += a[j];
        sum2 += a[j] * a[j];
      }
    }
  }
  NoiseSample s;
  s.applied_share = double(applied) / total;
  s.mean = sum / applied;
  s.variance = sum2 / applied - s.mean * s.mean;
  return s;
}

TEST(ActionNoise, GaussianMatchesThePaper) {
  const NoiseSample s = sample_noise("gaussian", 100000);
  EXPECT_NEAR(s.applied_share, 0.5, 0.005);
  EXPECT_NEAR(s.mean, 0.05, 0.003);
  EXPECT_NEAR(std::sqrt(s.variance), 0.2, 0.003);
}

TEST(ActionNoise, UniformMatchesThePaper) {
  const NoiseSample s = sample_noise("uniform", 100000);
  EXPECT_NEAR(s.applied_share, 0.5, 0.005);
  EXPECT_NEAR(s.mean, 0.0, 0.003);
  EXPECT_NEAR(s.variance, 0.4 * 0.4 / 12.0, 0.0005);
}

TEST(ActionNoise, PoissonChangesOnlyWhenTheDrawIsNonZero) {
  const NoiseSample s = sample_noise("poisson", 100000);
  // P(applied and k > 0) = 0.5 · (1 − e^{−0.2}).
  EXPECT_NEAR(s.applied_share, 0.5 * (1 - std::exp(-0.2)), 0.005);
  EXPECT_GE(s.mean, 1.0);
}

TEST(ActionNoise, UnknownNameSuggests) {
  try {
    make_action_noise("gausian");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown action noise 'gausian'; did you mean 'gaussian'? (known: gaussian, uniform, poisson)");
  }
  EXPECT_EQ(trajectory_type("type2"), 2);
  EXPECT_EQ(trajectory_type("gaussian"), 0);
}

}  // namespace
}  // namespace dspbench
