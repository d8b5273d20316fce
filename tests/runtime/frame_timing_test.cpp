// Timing percentiles: within the histogram's 2% of the exact values, stages that did not run are
// left out, and a frame's stage times add up.
#include "kobito/runtime/frame_timing.hpp"

#include <gtest/gtest.h>

namespace kobito::runtime {
namespace {

TEST(TimingStats, PercentilesWithinTwoPercentOfTheExact) {
  TimingStats stats;
  FrameTiming t;
  for (int i = 1; i <= 1000; ++i) {  // detect: 0.01 .. 10 ms in even steps
    t.Start(i, 0, 0);
    t[Stage::kDetect] = std::int64_t(i) * 10'000;
    stats.Add(t);
  }
  EXPECT_EQ(stats.count(Stage::kDetect), 1000);
  EXPECT_EQ(stats.count(Stage::kDraw), 0);  // never ran
  EXPECT_NEAR(stats.PercentileMs(Stage::kDetect, 0.5), 5.0, 0.1);
  EXPECT_NEAR(stats.PercentileMs(Stage::kDetect, 0.99), 9.9, 0.2);
  EXPECT_NEAR(stats.PercentileMs(Stage::kDetect, 1.0), 10.0, 1e-9);  // the max, exactly
  EXPECT_NEAR(stats.MeanMs(Stage::kDetect), 5.005, 1e-9);
  EXPECT_EQ(stats.PercentileMs(Stage::kDraw, 0.5), 0.0);
  EXPECT_NE(stats.Line().find("detect 5."), std::string::npos) << stats.Line();
  EXPECT_EQ(stats.Line().find("draw"), std::string::npos) << stats.Line();
  stats.Clear();
  EXPECT_EQ(stats.count(Stage::kDetect), 0);
}

TEST(FrameTiming, StagesAddUpAndStartClears) {
  FrameTiming t;
  t.Start(7, 100, 200);
  EXPECT_EQ(t[Stage::kSim], FrameTiming::kNone);
  t.Add(Stage::kSim, 300);
  t.Add(Stage::kSim, 400);
  EXPECT_EQ(t[Stage::kSim], 700);
  t.Start(8, 0, 0);
  EXPECT_EQ(t[Stage::kSim], FrameTiming::kNone);
  EXPECT_EQ(t.frame, 8);
}

}  // namespace
}  // namespace kobito::runtime
