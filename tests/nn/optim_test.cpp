#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "nn/optim.hpp"

namespace dspbench::nn {
namespace {

TEST(AdamW, TwoStepsMatchHandComputedValues) {
  ParameterStore store;
  const ParamSlot slot = store.add(1, 2);
  store.value(slot) << 1.0f, -3.0f;
  AdamW opt(store.size(), AdamWOptions{0.1f, 0.9f, 0.999f, 1e-8f, 0.01f});
  // Step 1, g = 0.5: p·(1 − 0.001) − 0.1/(0.1)·0.05/(sqrt(0.00025)/sqrt(0.001) + 1e-8) = 0.999 − 0.1.
  store.grad(slot) << 0.5f, 0.0f;
  opt.step(store);
  EXPECT_NEAR(store.value(slot)(0, 0), 0.899000002, 1e-6);
  // Zero gradient: only the decoupled decay acts (m = v = 0 ⇒ no Adam move).
  EXPECT_NEAR(store.value(slot)(0, 1), -3.0 * 0.999, 1e-6);
  // Step 2, g = −0.2 (bias corrections 1−0.9², 1−0.999²), computed in double offline.
  store.grad(slot) << -0.2f, 0.0f;
  opt.step(store);
  EXPECT_NEAR(store.value(slot)(0, 0), 0.8635404181145108, 2e-6);
  EXPECT_NEAR(store.value(slot)(0, 1), -3.0 * 0.999 * 0.999, 1e-6);
  EXPECT_EQ(opt.step_count(), 2);
}

TEST(Ema, BlendsTowardsParameters) {
  std::vector<float> ema{1.0f, 2.0f, 3.0f};
  const std::vector<float> p{3.0f, 2.0f, -1.0f};
  ema_update(ema.data(), p.data(), 3, 0.75f);
  EXPECT_FLOAT_EQ(ema[0], 1.5f);
  EXPECT_FLOAT_EQ(ema[1], 2.0f);
  EXPECT_FLOAT_EQ(ema[2], 2.0f);
  ema_update(ema.data(), p.data(), 3, 1.0f);
  EXPECT_FLOAT_EQ(ema[0], 1.5f);
  ema_update(ema.data(), p.data(), 3, 0.0f);
  EXPECT_FLOAT_EQ(ema[2], -1.0f);
}

TEST(ParameterStore, AlignsSlotsAndDetectsNonFinite) {
  ParameterStore store;
  const ParamSlot a = store.add(3, 3);
  const ParamSlot b = store.add(2, 5);
  EXPECT_EQ(a.offset, 0);
  EXPECT_EQ(b.offset % 16, 0);
  EXPECT_EQ(store.num_parameters(), 19u);
  EXPECT_TRUE(store.all_finite());
  store.value(b)(1, 4) = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(store.all_finite());
  store.value(b)(1, 4) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(store.all_finite());
  store.value(b)(1, 4) = 3e38f;
  store.value(a)(0, 0) = 3e38f;
  EXPECT_TRUE(store.all_finite());
}

}  // namespace
}  // namespace dspbench::nn
