// The authors' figures (turn and climb, docs/authors.md) on synthetic traces with known
// answers, and their scenario sections ("turn_window", "climb", random_outer_hub_rad)
// parsed and refused with the JSON path.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/scenario.hpp>
#include <wheg/engine/turn_climb_metrics.hpp>

namespace wheg::engine {
namespace {

constexpr double kDt_s = 0.01;  // 100 Hz, as the runner's pose trace

// A circle of radius r about (cx, cy) at yaw rate w (negative: clockwise), heading tangent.
std::vector<PoseSample> circle(double r_m, double w_rad_s, double duration_s) {
  std::vector<PoseSample> out;
  const double sign = w_rad_s < 0.0 ? -1.0 : 1.0;
  for (int k = 0; k <= static_cast<int>(std::lround(duration_s / kDt_s)); ++k) {
    const double t = k * kDt_s;
    const double yaw = w_rad_s * t;
    PoseSample p;
    p.t_s = t;
    // Centre to the left (w > 0) or right (w < 0) of the start heading +x.
    p.pose.p_world_body_m = {r_m * std::sin(yaw) * sign, sign * r_m * (1.0 - std::cos(yaw)), 0.1};
    p.pose.q_world_body = math::quat_yaw(yaw);
    out.push_back(p);
  }
  return out;
}

TEST(TurnMetrics, CircleOfKnownRadiusAndYawRate) {
  const auto trace = circle(0.8, -0.08, 11.0);
  TurnWindow w;
  w.from_s = 4.0;
  const TurnMetrics m = turn_metrics(trace, w);
  EXPECT_NEAR(m.yaw_rate_rad_s, -0.08, 1e-9);
  // Chords 0.25 s apart on a 0.8 m circle: 2 r sin(0.01) / 0.02 of the arc.
  EXPECT_NEAR(m.path_speed_m_s, 0.064 * std::sin(0.01) / 0.01, 1e-9);
  EXPECT_NEAR(m.radius_m, 0.8, 1e-4);
}

TEST(TurnMetrics, UnwrapsTheYawAndHonoursTheWindowEnd) {
  // 1 rad/s for 12 s crosses +-pi twice.
  const auto trace = circle(0.5, 1.0, 12.0);
  TurnWindow w;
  w.from_s = 1.0;
  w.to_s = 11.0;
  const TurnMetrics m = turn_metrics(trace, w);
  EXPECT_NEAR(m.yaw_rate_rad_s, 1.0, 1e-9);
  // Chords of 0.25 rad: 2 sin(0.125) / 0.25 of the arc.
  EXPECT_NEAR(m.radius_m, 0.5 * std::sin(0.125) / 0.125, 1e-9);
}

TEST(TurnMetrics, UndefinedWithoutTwoSamplesOrWithoutTurning) {
  const auto trace = circle(0.5, 1.0, 2.0);
  TurnWindow late;
  late.from_s = 5.0;
  EXPECT_TRUE(std::isnan(turn_metrics(trace, late).yaw_rate_rad_s));
  std::vector<PoseSample> still(300);
  for (std::size_t k = 0; k < still.size(); ++k) still[k].t_s = static_cast<double>(k) * kDt_s;
  TurnWindow w;
  w.from_s = 0.0;
  const TurnMetrics m = turn_metrics(still, w);
  EXPECT_EQ(m.yaw_rate_rad_s, 0.0);
  EXPECT_EQ(m.path_speed_m_s, 0.0);
  EXPECT_TRUE(std::isnan(m.radius_m));
}

// A climb: the chassis drives at 0.05 m/s, noses up linearly to 0.4 rad at 8 s and back
// to level at 10 s while rising from 0.065 m to 0.195 m (wheel centres 0.075 m above the
// 0.12 m top), then drives on level. The rear wheels (0.15 m behind the centre) pass the
// face x = 0.5 m when 0.05 t + 0.0023 > 0.65, i.e. at the sample t = 12.96 s.
constexpr double kSpeed_m_s = 0.05;
constexpr double kX0_m = 0.0023;

double pitch_up(double t) {
  if (t < 6.0 || t > 10.0) return 0.0;
  return t <= 8.0 ? 0.2 * (t - 6.0) : 0.2 * (10.0 - t);
}

double height(double t) {
  if (t < 6.0) return 0.065;
  if (t > 10.0) return 0.195;
  return 0.065 + 0.13 * (t - 6.0) / 4.0;
}

std::vector<PoseSample> climb_trace(double duration_s) {
  std::vector<PoseSample> out;
  for (int k = 0; k <= static_cast<int>(std::lround(duration_s / kDt_s)); ++k) {
    const double t = k * kDt_s;
    PoseSample p;
    p.t_s = t;
    p.pose.p_world_body_m = {kX0_m + kSpeed_m_s * t, 0.0, height(t)};
    // Nose up is a negative rotation about the chassis' y axis (x forward, z up).
    p.pose.q_world_body = math::quat_axis_angle({0.0, 1.0, 0.0}, -pitch_up(t));
    out.push_back(p);
  }
  return out;
}

const WheelCentres kCentres = {Vec3{0.15, 0.24, 0.0}, Vec3{0.15, -0.24, 0.0},
                               Vec3{-0.15, 0.24, 0.0}, Vec3{-0.15, -0.24, 0.0}};

ClimbBlock block() {
  ClimbBlock b;
  b.face_x_m = 0.5;
  b.top_z_m = 0.12;
  b.far_face_x_m = 1.2;
  b.until_s = 18.0;
  return b;
}

TEST(ClimbMetrics, NoseUpIsTheElevationOfTheChassisAxis) {
  EXPECT_NEAR(nose_up_rad(math::quat_axis_angle({0.0, 1.0, 0.0}, -0.3)), 0.3, 1e-12);
  // Yaw does not change it.
  const Quat q = math::quat_mul(math::quat_yaw(2.0), math::quat_axis_angle({0.0, 1.0, 0.0}, -0.3));
  EXPECT_NEAR(nose_up_rad(q), 0.3, 1e-12);
}

TEST(ClimbMetrics, SyntheticClimbWithKnownStartPeakAndOnTopTime) {
  const ClimbMetrics m = climb_metrics(climb_trace(25.0), kCentres, block());
  EXPECT_NEAR(m.start_s, 6.5, 0.011);  // 0.2 (t - 6) >= 0.1
  EXPECT_NEAR(m.on_top_s, 12.96, 1e-9);
  EXPECT_NEAR(m.duration_s, m.on_top_s - m.start_s, 1e-12);
  EXPECT_NEAR(m.max_nose_up_rad, 0.4, 1e-9);
  EXPECT_NEAR(m.speed_on_top_m_s, kSpeed_m_s, 1e-9);  // over 12.96-18 s
  EXPECT_NEAR(m.wheel_height_above_top_m, 0.075, 1e-9);
}

TEST(ClimbMetrics, WindowEndsAtTheFarFaceWithoutUntil) {
  ClimbBlock b = block();
  b.until_s.reset();
  // Ends where a front wheel reaches 1.2 m (t = 20.954 s); still the same slope and height.
  const ClimbMetrics m = climb_metrics(climb_trace(25.0), kCentres, b);
  EXPECT_NEAR(m.speed_on_top_m_s, kSpeed_m_s, 1e-9);
  EXPECT_NEAR(m.wheel_height_above_top_m, 0.075, 1e-9);
}

TEST(ClimbMetrics, ABriefVisitOnTopIsNotOnTop) {
  ClimbBlock b = block();
  b.hold_s = 30.0;  // longer than the trace: never on top for that long
  const ClimbMetrics m = climb_metrics(climb_trace(25.0), kCentres, b);
  EXPECT_NEAR(m.start_s, 6.5, 0.011);
  EXPECT_TRUE(std::isnan(m.on_top_s));
  EXPECT_TRUE(std::isnan(m.duration_s));
  EXPECT_TRUE(std::isnan(m.speed_on_top_m_s));
  EXPECT_NEAR(m.max_nose_up_rad, 0.4, 1e-9);  // over the whole trace
}

TEST(ClimbMetrics, ALevelDriveNeverStarts) {
  std::vector<PoseSample> flat = climb_trace(5.0);  // before the nose-up
  const ClimbMetrics m = climb_metrics(flat, kCentres, block());
  EXPECT_TRUE(std::isnan(m.start_s));
  EXPECT_TRUE(std::isnan(m.on_top_s));
  EXPECT_NEAR(m.max_nose_up_rad, 0.0, 1e-12);
}

// Scenario sections.
std::string doc(const std::string& extra) {
  return R"({"scene": "flat", "controller": "hopf", "duration_s": 10,
             "timeline": [{"t_s": 0, "v_m_s": 0.1, "h_m": 0.1, "mode": "legged"}])" +
         extra + "}";
}

Error error_of(const std::string& text) {
  auto s = parse_scenario(text, "t");
  EXPECT_FALSE(s.ok()) << "accepted: " << text;
  return s.ok() ? Error{} : s.error();
}

TEST(ScenarioParse, ReadsTheTurnWindowAndTheClimb) {
  const auto s = parse_scenario(doc(R"(, "turn_window": {"from_s": 4, "to_s": 9.5},
              "climb": {"face_x_m": 0.5, "top_z_m": 0.12, "far_face_x_m": 1.2, "until_s": 8},
              "start": {"collapsed": true, "random_outer_hub_rad": 0.15})"),
                                "t");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  ASSERT_TRUE(s->turn_window.has_value());
  EXPECT_EQ(s->turn_window->from_s, 4.0);
  EXPECT_EQ(s->turn_window->to_s, 9.5);
  ASSERT_TRUE(s->climb.has_value());
  EXPECT_EQ(s->climb->top_z_m, 0.12);
  EXPECT_EQ(s->climb->until_s, 8.0);
  EXPECT_EQ(s->climb->clearance_m, 0.065);  // the script's defaults
  EXPECT_EQ(s->start.random_outer_hub_rad, 0.15);
  // Every metric that applies, including the new ones.
  const auto has = [&](const char* m) {
    return std::find(s->metrics.begin(), s->metrics.end(), m) != s->metrics.end();
  };
  EXPECT_TRUE(has("turn_radius_m"));
  EXPECT_TRUE(has("climb_duration_s"));
}

TEST(ScenarioParse, LeavesTheTurnAndClimbMetricsOutWithoutTheirSections) {
  const auto s = parse_scenario(doc(""), "t");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  for (const auto& m : s->metrics) {
    EXPECT_FALSE(m.starts_with("turn_") || m.starts_with("climb_")) << m;
  }
}

TEST(ScenarioParse, RefusesBadTurnAndClimbSectionsWithTheirPath) {
  struct Case {
    std::string extra, field, message_has;
  };
  const Case cases[] = {
      {R"(, "turn_window": {"from_s": 10})", "turn_window.from_s", "[0, 10)"},
      {R"(, "turn_window": {"from_s": 4, "to_s": 3})", "turn_window.to_s", "(4, 10]"},
      {R"(, "turn_window": {"from_s": 4, "width": 3})", "turn_window.width", "unknown key"},
      {R"(, "climb": {"face_x_m": 0.5, "top_z_m": 0.12})", "climb.far_face_x_m", "required"},
      {R"(, "climb": {"face_x_m": 0.5, "top_z_m": 0.12, "far_face_x_m": 0.4})",
       "climb.far_face_x_m", "(0.5, 1000]"},
      {R"(, "climb": {"face_x_m": 0.5, "top_z_m": 0.12, "far_face_x_m": 1.2, "until_s": 11})",
       "climb.until_s", "(0, 10]"},
      {R"(, "climb": {"face_x_m": 0.5, "top_z_m": 0.12, "far_face_x_m": 1.2, "hold_s": -1})",
       "climb.hold_s", "[0, 60]"},
      {R"(, "start": {"random_outer_hub_rad": 0})", "start.random_outer_hub_rad", "(0, 3.14"},
      {R"(, "start": {"random_outer_hub": true, "random_outer_hub_rad": 0.1})",
       "start.random_outer_hub_rad", "together"},
      {R"(, "expect": {"climb_duration_s": {"max": 10}})", "expect.climb_duration_s", "\"climb\""},
      {R"(, "metrics": ["turn_radius_m"])", "metrics[0]", "\"turn_window\""},
  };
  for (const auto& c : cases) {
    const Error e = error_of(doc(c.extra));
    EXPECT_EQ(e.field, c.field) << c.extra << ": " << e.describe();
    EXPECT_NE(e.message.find(c.message_has), std::string::npos) << c.extra << ": " << e.describe();
  }
}

}  // namespace
}  // namespace wheg::engine
