#include <gtest/gtest.h>

#include <array>

#include "diffusion/noise_schedule.hpp"

namespace dspbench::diffusion {
namespace {

struct Row {
  double t, alpha, sigma, std, ratio, coeff;
};

void expect_table(ScheduleKind kind, const std::array<Row, 6>& table) {
  const NoiseSchedule schedule(kind);
  const DdpmCoefficients c = ddpm_coefficients(schedule, 5);
  ASSERT_EQ(c.t.size(), 6u);
  for (int i = 0; i <= 5; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(c.t[i], table[i].t, 1e-9);
    EXPECT_NEAR(c.alpha[i], table[i].alpha, 1e-7);
    EXPECT_NEAR(c.sigma[i], table[i].sigma, 1e-7);
    if (i == 0) continue;
    EXPECT_NEAR(c.std[i], table[i].std, 1e-7);
    EXPECT_NEAR(c.ratio[i], table[i].ratio, 1e-7);
    EXPECT_NEAR(c.eps_coeff[i], table[i].coeff, 1e-7);
  }
}

// Spec §6 reference tables (double precision).
TEST(NoiseSchedule, LinearMatchesReferenceTable) {
  expect_table(ScheduleKind::kLinear, {{
                                          {0.001, 0.99994503, 0.01048542, 0, 0, 0},
                                          {0.2008, 0.81006954, 0.58633381, 0.01048432, 1.23439406, 0.00018187},
                                          {0.4006, 0.44112818, 0.89744411, 0.54797011, 1.83635863, 0.20860515},
                                          {0.6004, 0.16147438, 0.98687690, 0.84626323, 2.73187724, 0.29873815},
                                          {0.8002, 0.03973185, 0.99921038, 0.95729171, 4.06410442, 0.23983039},
                                          {1.0, 0.00657159, 0.99997841, 0.98546936, 6.04600547, 0.16514096},
                                      }});
}

TEST(NoiseSchedule, CosineMatchesReferenceTable) {
  expect_table(ScheduleKind::kCosine, {{
                                          {0.001, 0.99997936, 0.00642528, 0, 0, 0},
                                          {0.19972, 0.94813990, 0.31785332, 0.00642410, 1.05467490, 0.00015864},
                                          {0.39844, 0.80610161, 0.59177714, 0.28277665, 1.17620395, 0.14514858},
                                          {0.59716, 0.58737695, 0.80931349, 0.50078423, 1.37237530, 0.31530200},
                                          {0.79588, 0.31277370, 0.94982768, 0.72121624, 1.87796145, 0.36719950},
                                          {0.9946, 0.00841553, 0.99996459, 0.94951743, 37.16622872, 0.02427505},
                                      }});
}

TEST(NoiseSchedule, RangesAndParsing) {
  EXPECT_EQ(NoiseSchedule(ScheduleKind::kLinear).t_max(), 1.0);
  EXPECT_EQ(NoiseSchedule(ScheduleKind::kCosine).t_max(), 0.9946);
  EXPECT_EQ(NoiseSchedule(ScheduleKind::kCosine).t_min(), 1e-3);
  EXPECT_EQ(parse_schedule("linear"), ScheduleKind::kLinear);
  EXPECT_EQ(schedule_name(parse_schedule("cosine")), "cosine");
  EXPECT_THROW(parse_schedule("sigmoid"), std::exception);
  const NoiseSchedule cosine(ScheduleKind::kCosine);
  for (double t : {0.01, 0.5, 0.99}) {
    EXPECT_NEAR(cosine.alpha(t) * cosine.alpha(t) + cosine.sigma(t) * cosine.sigma(t), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace dspbench::diffusion
