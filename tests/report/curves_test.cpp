#include "report/curves.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "../error_text.hpp"

namespace dspbench::report {
namespace {

CurveSeries series(std::vector<std::vector<double>> seeds_by_step) {
  CurveSeries s;
  s.task = "NeedlePick";
  s.setting = "(25,25) gaussian";
  s.method = "dsp";
  s.runs = static_cast<int>(seeds_by_step.front().size());
  int step = 0;
  for (const auto& v : seeds_by_step) s.by_step[step += 2000] = v;
  return s;
}

TEST(Curves, FlatMeansTheLastThreeMeansWithinTheTolerance) {
  EXPECT_TRUE(series({{0.0, 0.0}, {0.1, 0.1}, {0.5, 0.6}, {0.6, 0.5}, {0.55, 0.6}}).flat(0.1));
  EXPECT_FALSE(series({{0.0, 0.0}, {0.1, 0.1}, {0.3, 0.3}, {0.4, 0.4}, {0.5, 0.5}}).flat(0.1));  // still rising
  EXPECT_FALSE(series({{0.0, 0.0}, {0.6, 0.6}, {0.3, 0.3}, {0.3, 0.3}, {0.45, 0.45}}).flat(0.1));
  EXPECT_TRUE(series({{0.1}, {0.1}, {0.5}, {0.5}, {0.5}}).flat(0.01));
  EXPECT_FALSE(series({{0.5}, {0.5}, {0.5}, {0.5}}).flat(0.1));  // four checkpoints are too few to judge
  EXPECT_EQ(series({{0.1, 0.1}, {0.5, 0.6}, {0.6, 0.5}, {0.55, 0.65}}).describe_tail(),
            "NeedlePick (25,25) gaussian dsp: 0.55 0.55 0.60 at steps 4000-8000 (2 seeds)");
}

TEST(Curves, ParseReadsStepsAndRatesAndNamesABadLine) {
  const std::string header = "step,episodes,successes,success_rate,mean_return,non_finite_episodes,non_finite_action_step\n";
  const auto points = parse_curve(header + "2000,50,10,0.2000,-40.0,0,\n4000,50,20,0.4000,-30.0,0,\n", "c.curve.csv");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].first, 4000);
  EXPECT_DOUBLE_EQ(points[1].second, 0.4);
  EXPECT_EQ(testing::error_text([&] { parse_curve(header + "2000,50,10,0.2,-4,0,\n1000,50,10,0.2,-4,0,\n", "c.curve.csv"); }),
            "curve 'c.curve.csv': line 4: expected increasing step, episodes, successes and a success rate in [0, 1], got "
            "'1000,50,10,0.2,-4,0,'");
  EXPECT_EQ(testing::error_text([] { parse_curve("step,recall\n", "c.curve.csv"); }),
            "curve 'c.curve.csv': line 2: expected the header 'step,episodes,successes,success_rate,...'");
}

TEST(Curves, TheFigureHasOneBlockPerSeriesOfTheTask) {
  std::vector<CurveSeries> all = {series({{0.2, 0.4}, {0.5, 0.5}, {0.5, 0.5}}), series({{0.1}, {0.2}, {0.9}})};
  all[1].method = "dp";
  CurveSeries other = all[0];
  other.task = "PegTransfer";
  all.push_back(other);
  const CurveFigureText text = curve_figure_text(all, "NeedlePick", "curves_NeedlePick.dat");
  EXPECT_EQ(text.series, 2);
  EXPECT_EQ(text.data,
            "# (25,25) gaussian dsp: step mean min max over 2 seeds\n2000 0.3 0.2 0.4\n4000 0.5 0.5 0.5\n6000 0.5 0.5 0.5\n\n\n"
            "# (25,25) gaussian dp: step mean min max over 1 seeds\n2000 0.1 0.1 0.1\n4000 0.2 0.2 0.2\n6000 0.9 0.9 0.9\n\n\n");
  EXPECT_NE(text.plot.find("title '(25,25) gaussian dp (not flat)'"), std::string::npos);
  EXPECT_NE(text.plot.find("index 1 using 1:2:3:4 with yerrorlines"), std::string::npos);
}

}  // namespace
}  // namespace dspbench::report
