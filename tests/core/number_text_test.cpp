// The suite's number formats (core/number_text.hpp): the tables, curves and result files print
// through these, so a change here changes committed bytes.
#include "core/number_text.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dspbench::text {
namespace {

TEST(NumberText, FixedIsPrintfsFixed) {
  EXPECT_EQ(fixed(0.5, 2), "0.50");
  EXPECT_EQ(fixed(0.125, 2), "0.12");  // printf rounds the exact binary value half to even
  EXPECT_EQ(fixed(2.0 / 3.0, 4), "0.6667");
  EXPECT_EQ(fixed(-0.001, 2), "-0.00");
  EXPECT_EQ(fixed(1234.5, 0), "1234");
}

TEST(NumberText, TwoDigitsPrintsNoNegativeZero) {
  EXPECT_EQ(two_digits(0.456), "0.46");
  EXPECT_EQ(two_digits(1.0), "1.00");
  EXPECT_EQ(two_digits(-0.004), "0.00");  // a CI bound just below zero
  EXPECT_EQ(two_digits(-0.0), "0.00");
  EXPECT_EQ(two_digits(-0.006), "-0.01");  // a real negative keeps its sign
  EXPECT_EQ(two_digits(-0.25), "-0.25");
  EXPECT_EQ(two_digits(std::nan("")), fixed(std::nan(""), 2));
}

TEST(NumberText, FloatTextAndShortestReadBack) {
  EXPECT_EQ(float_text(0.1f), "0.100000001");
  EXPECT_EQ(static_cast<float>(std::stod(float_text(0.1f))), 0.1f);
  EXPECT_EQ(shortest(0.2), "0.2");
  EXPECT_EQ(shortest(1e-7), "1e-07");
  EXPECT_EQ(std::stod(shortest(1.0 / 3.0)), 1.0 / 3.0);
}

}  // namespace
}  // namespace dspbench::text
