#include <gtest/gtest.h>

#include <wheg/core/tick_timing.hpp>

namespace wheg {
namespace {

using namespace std::chrono_literals;

TEST(TickTiming, MeasuresThePeriodErrorOverTheWindow) {
  TickTiming timing(100);
  EXPECT_EQ(timing.summary().periods, 0U);
  auto t = TickTiming::Time{} + 1s;
  timing.tick(t, 0.02);  // the first tick starts the run: no period yet
  EXPECT_EQ(timing.summary().periods, 0U);
  // 98 periods on time, one 1 ms late, one 5 ms late.
  for (int i = 0; i < 98; ++i) timing.tick(t += 20ms, 0.02);
  timing.tick(t += 21ms, 0.02);
  timing.tick(t += 25ms, 0.02);
  const auto s = timing.summary();
  EXPECT_EQ(s.periods, 100U);
  EXPECT_NEAR(s.period_error_p99_s, 0.001, 1e-9);
  EXPECT_NEAR(s.period_error_max_s, 0.005, 1e-9);
  // The window slides: 100 more periods on time push the late ones out.
  for (int i = 0; i < 100; ++i) timing.tick(t += 20ms, 0.02);
  EXPECT_EQ(timing.summary().periods, 100U);
  EXPECT_NEAR(timing.summary().period_error_max_s, 0.0, 1e-9);
}

TEST(TickTiming, AGapAfterRestartOrAtFullSpeedIsNotCounted) {
  TickTiming timing(10);
  auto t = TickTiming::Time{} + 1s;
  timing.tick(t, 0.02);
  timing.tick(t += 20ms, 0.02);
  timing.restart();            // paused for a second
  timing.tick(t += 1s, 0.02);  // resumes: starts a new run
  timing.tick(t += 20ms, 0.02);
  timing.tick(t += 3ms, 0.0);  // as fast as possible: no expected period
  const auto s = timing.summary();
  EXPECT_EQ(s.periods, 2U);
  EXPECT_NEAR(s.period_error_max_s, 0.0, 1e-9);
}

}  // namespace
}  // namespace wheg
