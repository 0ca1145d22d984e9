#include <gtest/gtest.h>

#include "core/dataset.hpp"
#include "core/error.hpp"
#include "../error_text.hpp"

namespace dspbench {
namespace {

// Column 0 spans [0, 2]; column 1 is the motor-lag jitter of an end-effector angle (1e-4 wide).
MatRM two_columns() {
  MatRM m(3, 2);
  m << 0.0f, 0.5f, 1.0f, 0.50005f, 2.0f, 0.5001f;
  return m;
}

TEST(MinMaxNormalizer, TheFirstRulesStretchJitterToTheWholeRange) {
  const MinMaxNormalizer n = MinMaxNormalizer::fit(two_columns());  // floor 0: range < 1e-6 → 1 only
  const MatRM out = n.normalized(two_columns());
  EXPECT_FLOAT_EQ(out(0, 1), -1.0f);
  EXPECT_NEAR(out(2, 1), 1.0f, 1e-3);  // 1e-4 of jitter becomes the full [−1, 1]
}

TEST(MinMaxNormalizer, AFloorKeepsNearConstantColumnsNearZero) {
  const MinMaxNormalizer n = MinMaxNormalizer::fit(two_columns(), /*range_floor=*/0.01);
  const MatRM out = n.normalized(two_columns());
  EXPECT_FLOAT_EQ(out(0, 0), -1.0f);  // a column wider than the floor is untouched
  EXPECT_FLOAT_EQ(out(2, 0), 1.0f);
  EXPECT_FLOAT_EQ(n.range[1], 0.01f);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(out(i, 1)), 0.011f);  // centred, 1e-4 / 0.01 wide
  // A state 0.005 off the column's midpoint is at the edge of the training range, not 100 ranges out.
  MatRM off(1, 2);
  off << 1.0f, 0.50005f + 0.005f;
  n.normalize(off);
  EXPECT_NEAR(off(0, 1), 1.0f, 1e-3);
  MatRM back = n.normalized(two_columns());
  n.unnormalize(back);
  EXPECT_TRUE(back.isApprox(two_columns(), 1e-5f));
}

TEST(MinMaxNormalizer, TheClipBoundsStatesOffTheDemonstrations) {
  const MinMaxNormalizer n = MinMaxNormalizer::fit(two_columns(), 0.01, /*clip=*/1.5);
  MatRM far(1, 2);
  far << 10.0f, -3.0f;
  n.normalize(far);
  EXPECT_FLOAT_EQ(far(0, 0), 1.5f);
  EXPECT_FLOAT_EQ(far(0, 1), -1.5f);
  const MatRM inside = n.normalized(two_columns());  // the training data is never clipped
  EXPECT_FLOAT_EQ(inside(2, 0), 1.0f);
}

TEST(MinMaxNormalizer, NegativeSettingsAreRefused) {
  EXPECT_EQ(testing::error_text([] { MinMaxNormalizer::fit(two_columns(), -1.0); }),
            "normalizer: the range floor and the clip must not be negative");
}

TEST(NormalizationOptions, DescribeNamesFloorAndClip) {
  EXPECT_EQ(NormalizationOptions{}.describe(),
            "minmax[-1,1] fitted on the training set; inputs: range floor 0.01 (raw units, centred), clipped to +-1.5; "
            "actions: range<1e-6 -> 1, not clipped");
  EXPECT_EQ((NormalizationOptions{0, 0}).describe(),
            "minmax[-1,1] fitted on the training set; inputs: range<1e-6 -> 1, not clipped; actions: range<1e-6 -> 1, "
            "not clipped");
}

}  // namespace
}  // namespace dspbench
