// Metrics from synthetic pose traces (known answers) and expectations on them.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/metrics.hpp>

namespace wheg::engine {
namespace {

constexpr double kPi = std::numbers::pi;

BodyPose pose(double x, double y, double z, double yaw) {
  BodyPose p;
  p.p_world_body_m = {x, y, z};
  p.q_world_body = math::quat_yaw(yaw);
  return p;
}

StaticGeometry flat() {
  StaticGeometry g;
  g.ground_plane = true;
  return g;
}

// 100 Hz samples of a chassis moving at v along a heading yaw0, bobbing with amplitude a.
std::vector<PoseSample> straight(double v, double yaw0, double a, double duration_s) {
  std::vector<PoseSample> s;
  for (int k = 0; k <= static_cast<int>(std::lround(duration_s * 100)); ++k) {
    const double t = k * 0.01;
    s.push_back({t, pose(1.0 + v * t * std::cos(yaw0), 2.0 + v * t * std::sin(yaw0),
                         0.1 + a * std::sin(2.0 * kPi * t), yaw0)});
  }
  return s;
}

TEST(TrialMetrics, StraightLineInTheStartFrame) {
  const double yaw0 = 0.7;
  const auto trace = straight(0.2, yaw0, 0.01, 10.0);
  MetricsWindow w;
  w.from_s = 1.0;
  w.wheel_centre_above_com_m = 0.02;
  const TrialMetrics m = trial_metrics(trace, flat(), w);
  EXPECT_NEAR(m.height_mean_m, 0.12, 1e-4);
  EXPECT_NEAR(m.height_sd_m, 0.01 / std::sqrt(2.0), 2e-4);  // a sine's SD
  EXPECT_NEAR(m.speed_mean_m_s, 0.2, 1e-9);
  EXPECT_NEAR(m.path_speed_m_s, 0.2, 1e-9);
  EXPECT_NEAR(m.final_x_m, 2.0, 1e-9);  // along the start heading, from the start
  EXPECT_NEAR(m.final_y_m, 0.0, 1e-9);
  EXPECT_NEAR(m.y_over_x, 0.0, 1e-9);
  EXPECT_NEAR(m.yaw_change_rad, 0.0, 1e-12);
  EXPECT_FALSE(m.obstacle_crossed.has_value());
}

TEST(TrialMetrics, HeightIsAboveTheTerrainUnderTheChassis) {
  StaticGeometry g;
  HeightfieldGrid hf;
  hf.x0_m = -5.0;
  hf.y0_m = -5.0;
  hf.dx_m = hf.dy_m = 1.0;
  hf.nx = hf.ny = 11;
  hf.z_m.assign(121, 0.05);  // a plateau 5 cm up
  g.heightfield = hf;
  std::vector<PoseSample> trace;
  for (int k = 0; k < 200; ++k) trace.push_back({k * 0.01, pose(0.001 * k, 0.0, 0.15, 0.0)});
  MetricsWindow w;
  w.from_s = 0.0;
  const auto m = trial_metrics(trace, g, w);
  EXPECT_NEAR(m.height_mean_m, 0.10, 1e-9);
  EXPECT_NEAR(m.height_sd_m, 0.0, 1e-6);
}

TEST(TrialMetrics, TurnAccumulatesTheUnwrappedYawAndDrift) {
  // A full circle and a quarter of radius 1 m, counter-clockwise, starting at the origin
  // heading +x: the centre is at (0, 1).
  std::vector<PoseSample> trace;
  const double w = 0.5;
  const double t_end_s = 2.5 * kPi / w;
  for (int k = 0; k * 0.01 <= t_end_s; ++k) {
    const double t = k * 0.01;
    const double a = w * t;
    trace.push_back({t, pose(std::sin(a), 1.0 - std::cos(a), 0.1, a)});
  }
  MetricsWindow win;
  win.from_s = 0.0;
  win.goal = CrossingGoal{0.5, std::nullopt};
  const auto m = trial_metrics(trace, flat(), win);
  const double turned = w * trace.back().t_s;
  EXPECT_NEAR(m.yaw_change_rad, turned, 1e-9);
  EXPECT_NEAR(m.final_x_m, std::sin(turned), 1e-9);
  EXPECT_NEAR(m.final_y_m, 1.0 - std::cos(turned), 1e-9);
  EXPECT_NEAR(m.path_speed_m_s, 0.5, 1e-3);
  ASSERT_TRUE(m.obstacle_crossed.has_value());
  EXPECT_TRUE(*m.obstacle_crossed);
}

TEST(TrialMetrics, YOverXIsUndefinedWithoutForwardTravel) {
  std::vector<PoseSample> trace;
  for (int k = 0; k < 100; ++k) trace.push_back({k * 0.01, pose(0.0, 0.0, 0.1, 0.01 * k)});
  const auto m = trial_metrics(trace, flat(), MetricsWindow{});
  EXPECT_TRUE(std::isnan(m.y_over_x));
}

TEST(TrialMetrics, GoalNeedsDistanceAndTheLateralBand) {
  const auto trace = straight(0.1, 0.0, 0.0, 10.0);  // ends 1 m ahead
  MetricsWindow w;
  w.goal = CrossingGoal{0.9, std::nullopt};
  EXPECT_TRUE(*trial_metrics(trace, flat(), w).obstacle_crossed);
  w.goal = CrossingGoal{1.1, std::nullopt};
  EXPECT_FALSE(*trial_metrics(trace, flat(), w).obstacle_crossed);
  auto drift = trace;
  for (auto& s : drift) s.pose.p_world_body_m[1] += 0.05 * s.t_s;  // 0.5 m to the left
  w.goal = CrossingGoal{0.9, 0.3};
  EXPECT_FALSE(*trial_metrics(drift, flat(), w).obstacle_crossed);
}

TEST(FinalPositionVariance, AboutTheLineOrAboutTheMean) {
  std::vector<TrialMetrics> t(4);
  const double ys[] = {0.1, -0.1, 0.2, 0.0};
  const double xs[] = {3.0, 3.2, 2.8, 3.0};
  for (int i = 0; i < 4; ++i) {
    t[i].final_x_m = xs[i];
    t[i].final_y_m = ys[i];
  }
  // About y = 0: the mean of y^2.
  EXPECT_NEAR(final_position_variance_m2(t, VarianceReference::about_y0),
              (0.01 + 0.01 + 0.04 + 0.0) / 4.0, 1e-12);
  // About the mean end point (3.0, 0.05): both coordinates.
  const double vx = (0.0 + 0.04 + 0.04 + 0.0) / 4.0;
  const double vy = (0.0025 + 0.0225 + 0.0225 + 0.0025) / 4.0;
  EXPECT_NEAR(final_position_variance_m2(t, VarianceReference::about_mean), vx + vy, 1e-12);
}

TEST(Spread, SkipsUndefinedValues) {
  const auto s = spread({1.0, 3.0, std::nan("")});
  EXPECT_EQ(s.count, 2U);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  EXPECT_TRUE(std::isnan(spread({}).mean));
}

ScenarioMetrics three_trials() {
  ScenarioMetrics m;
  m.trials.resize(3);
  const double sd[] = {0.004, 0.006, 0.011};
  for (int i = 0; i < 3; ++i) {
    m.trials[i].height_sd_m = sd[i];
    m.trials[i].obstacle_crossed = i != 1;
  }
  m.final_position_variance_m2 = 0.02;
  m.obstacle_crossed_fraction = 2.0 / 3.0;
  return m;
}

Expectation expect(std::string metric, Aggregate of, std::optional<double> min,
                   std::optional<double> max) {
  Expectation e;
  e.metric = std::move(metric);
  e.of = of;
  e.min = min;
  e.max = max;
  return e;
}

TEST(Expectations, AggregatesOverTrials) {
  const auto m = three_trials();
  // mean 0.007
  EXPECT_TRUE(check(expect("height_sd_m", Aggregate::mean, std::nullopt, 0.008), m).passed);
  EXPECT_FALSE(check(expect("height_sd_m", Aggregate::mean, std::nullopt, 0.006), m).passed);
  EXPECT_FALSE(check(expect("height_sd_m", Aggregate::max, std::nullopt, 0.01), m).passed);
  EXPECT_TRUE(check(expect("height_sd_m", Aggregate::min, 0.003, 0.005), m).passed);
  const auto each = check(expect("height_sd_m", Aggregate::each, std::nullopt, 0.01), m);
  EXPECT_FALSE(each.passed);
  EXPECT_DOUBLE_EQ(each.value, 0.011);
  EXPECT_NE(each.message.find("trial 2"), std::string::npos) << each.message;
  const auto r = check(expect("height_sd_m", Aggregate::mean, std::nullopt, 0.006), m);
  EXPECT_NE(r.message.find("> max 0.006"), std::string::npos) << r.message;
  EXPECT_NEAR(r.value, 0.007, 1e-12);
}

TEST(Expectations, ScenarioNumbersAndBooleans) {
  const auto m = three_trials();
  EXPECT_TRUE(check(expect("final_position_variance_m2", Aggregate::mean, 0.01, 0.03), m).passed);
  EXPECT_FALSE(
      check(expect("final_position_variance_m2", Aggregate::mean, 0.03, std::nullopt), m).passed);
  EXPECT_TRUE(
      check(expect("obstacle_crossed_fraction", Aggregate::mean, 0.6, std::nullopt), m).passed);
  Expectation crossed;
  crossed.metric = "obstacle_crossed";
  crossed.of = Aggregate::all;
  crossed.equals = true;
  EXPECT_FALSE(check(crossed, m).passed);  // trial 1 did not cross
  crossed.of = Aggregate::any;
  EXPECT_TRUE(check(crossed, m).passed);
}

TEST(Expectations, UndefinedValuesFail) {
  ScenarioMetrics m;
  m.trials.resize(2);
  m.trials[0].y_over_x = std::nan("");
  m.trials[1].y_over_x = 0.1;
  const auto r = check(expect("y_over_x", Aggregate::mean, -1.0, 1.0), m);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.message.find("undefined"), std::string::npos) << r.message;
  EXPECT_FALSE(
      check(expect("height_sd_m", Aggregate::mean, std::nullopt, 1.0), ScenarioMetrics{}).passed);
}

TEST(MetricCatalogue, NamesAreUniqueAndFindable) {
  // Every per-trial number is mapped by name (the turn and climb figures default to NaN,
  // "not measured", so give them values).
  TrialMetrics t;
  t.turn = TurnMetrics{0.0, 0.0, 0.0};
  t.climb = ClimbMetrics{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (const auto& m : metric_catalogue()) {
    EXPECT_EQ(find_metric(m.name), &m);
    if (m.kind == MetricKind::per_trial_number) {
      EXPECT_FALSE(std::isnan(trial_number(t, m.name))) << m.name;
    }
  }
  EXPECT_EQ(find_metric("nope"), nullptr);
}

}  // namespace
}  // namespace wheg::engine
