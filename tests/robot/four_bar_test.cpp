#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {
namespace {

constexpr double kPi = std::numbers::pi;

FourBar table_v() {
  auto robot = default_robot_description();
  EXPECT_TRUE(robot.ok());
  return robot->wheels[0].four_bar;
}

double dist(Vec2 a, Vec2 b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
double norm(Vec2 a) {
  return std::hypot(a.x, a.y);
}
double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
double angle_between(Vec2 from, Vec2 to) {  // signed, counter-clockwise from `from`
  return std::atan2(cross(from, to), from.x * to.x + from.y * to.y);
}
Vec2 sub(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}

TEST(FourBar, WorkingRangeOfTableV) {
  const auto w = working_range(table_v());
  // facts.md 3.2: roughly 37 mm to 127 mm; DA + AP = 127.3 mm bounds it.
  EXPECT_NEAR(w.reach_min_m, 0.037, 0.001);
  EXPECT_NEAR(w.reach_max_m, 0.127, 0.001);
  EXPECT_LT(w.reach_max_m, 0.065 + 0.0623);
  EXPECT_GT(w.offset_at_reach_min_rad, w.offset_at_reach_max_rad);
}

TEST(FourBar, RangeEndsAreTheLinkageSingularities) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  // Shortest reach: A, B, C collinear, B between them (the inner hub's dead point).
  auto lo = arc_fk(fb, HubAngles{0.0, w.offset_at_reach_min_rad});
  ASSERT_TRUE(lo.ok());
  EXPECT_NEAR(dist(lo->A, lo->C), fb.AB_m + fb.CB_m, 1e-9);
  // The reach is stationary in the offset there: FK fixes it to about sqrt(rounding).
  EXPECT_NEAR(norm(lo->P), w.reach_min_m, 1e-8);
  // Longest reach: Table V reaches the toggle (D, C, B collinear) before the arc points
  // straight out.
  auto hi = arc_fk(fb, HubAngles{0.0, w.offset_at_reach_max_rad});
  ASSERT_TRUE(hi.ok());
  EXPECT_NEAR(norm(hi->B), fb.DC_m + fb.CB_m, 1e-9);
  EXPECT_NEAR(norm(hi->P), w.reach_max_m, 1e-9);
  // Past either end the loop cannot close: the circle of C is too far from A for the
  // chain A-B-C at its longest.
  for (double e : {w.offset_at_reach_min_rad + 1e-4, w.offset_at_reach_min_rad + 0.3}) {
    const Vec2 c{fb.DC_m * std::cos(e), fb.DC_m * std::sin(e)};
    EXPECT_GT(dist(c, Vec2{fb.DA_m, 0.0}), fb.AB_m + fb.CB_m);
    EXPECT_FALSE(arc_fk(fb, HubAngles{0.0, e}).ok());
  }
  EXPECT_FALSE(arc_fk(fb, HubAngles{0.0, w.offset_at_reach_max_rad - 1e-4}).ok());
}

TEST(FourBar, LoopClosesAcrossTheRange) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  for (double phi_o : {0.0, 1.3, -2.9}) {
    for (int i = 0; i <= 200; ++i) {
      const double e = w.offset_at_reach_max_rad +
                       (w.offset_at_reach_min_rad - w.offset_at_reach_max_rad) * i / 200.0;
      auto j = arc_fk(fb, HubAngles{phi_o, phi_o + e});
      ASSERT_TRUE(j.ok()) << e;
      SCOPED_TRACE(e);
      EXPECT_NEAR(norm(j->A), fb.DA_m, 1e-12);
      EXPECT_NEAR(norm(j->C), fb.DC_m, 1e-12);
      EXPECT_NEAR(dist(j->A, j->B), fb.AB_m, 1e-12);
      EXPECT_NEAR(dist(j->A, j->P), fb.AP_m, 1e-12);
      EXPECT_NEAR(dist(j->B, j->C), fb.CB_m, 1e-9);
      // B lies alpha_AB clockwise of P, seen from A.
      EXPECT_NEAR(angle_between(sub(j->B, j->A), sub(j->P, j->A)), fb.alpha_AB_rad, 1e-12);
      // Hub angles are where A and C sit.
      EXPECT_NEAR(std::remainder(std::atan2(j->A.y, j->A.x) - phi_o, 2 * kPi), 0.0, 1e-12);
      EXPECT_NEAR(std::remainder(std::atan2(j->C.y, j->C.x) - phi_o - e, 2 * kPi), 0.0, 1e-12);
      // The branch: the arc trails the forward (counter-clockwise) rotation.
      EXPECT_LE(cross(j->A, sub(j->P, j->A)), 1e-15);
    }
  }
}

TEST(FourBar, ForwardOfInverseIsIdentityOverTheWorkspace) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  double worst = 0.0;
  for (int i = 0; i <= 60; ++i) {
    const double reach = w.reach_min_m + (w.reach_max_m - w.reach_min_m) * i / 60.0;
    for (int k = 0; k < 36; ++k) {
      const double a = -kPi + 2 * kPi * k / 36.0 + 0.01;
      const Vec2 p{reach * std::cos(a), reach * std::sin(a)};
      auto hubs = arc_ik(fb, p);
      ASSERT_TRUE(hubs.ok()) << reach;
      EXPECT_GT(hubs->outer_rad, -kPi - 1e-12);
      EXPECT_LE(hubs->outer_rad, kPi + 1e-12);
      auto j = arc_fk(fb, *hubs);
      ASSERT_TRUE(j.ok());
      worst = std::fmax(worst, dist(j->P, p));
    }
  }
  // Sub-micrometre with a margin of a hundred; the worst case (about 2e-9 m) sits at
  // reach_min, where the tip is stationary in the offset and FK sees sqrt(rounding).
  EXPECT_LT(worst, 1e-8);
}

TEST(FourBar, InverseOfForwardIsIdentity) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  for (int i = 1; i < 100; ++i) {
    const double e = w.offset_at_reach_max_rad +
                     (w.offset_at_reach_min_rad - w.offset_at_reach_max_rad) * i / 100.0;
    const HubAngles hubs{0.4, 0.4 + e};
    auto j = arc_fk(fb, hubs);
    ASSERT_TRUE(j.ok());
    auto back = arc_ik(fb, j->P);
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->outer_rad, hubs.outer_rad, 1e-7);
    EXPECT_NEAR(back->offset_rad(), e, 1e-7);
  }
}

TEST(FourBar, UnreachableTipsAreRefusedWithTheRange) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  for (Vec2 p : {Vec2{0.0, 0.0}, Vec2{0.0, -0.02}, Vec2{0.0, w.reach_min_m - 1e-6},
                 Vec2{w.reach_max_m + 1e-6, 0.0}, Vec2{0.0, -0.2}}) {
    auto hubs = arc_ik(fb, p);
    ASSERT_FALSE(hubs.ok()) << p.x << " " << p.y;
    const std::string message = hubs.error().message;
    EXPECT_NE(message.find("outside the working range [0.0372335, 0.127273] m"), std::string::npos)
        << message;
    EXPECT_EQ(message.find("nan"), std::string::npos);
  }
  EXPECT_FALSE(offset_for_reach(fb, 0.2).ok());
  EXPECT_FALSE(offset_for_reach(fb, 0.01).ok());
  EXPECT_FALSE(offset_for_reach(fb, std::nan("")).ok());
  EXPECT_NE(offset_for_reach(fb, 0.2).error().message.find("reach 0.2 m"), std::string::npos);
  EXPECT_FALSE(reach_for_offset(fb, w.offset_at_reach_min_rad + 0.01).ok());
  EXPECT_FALSE(reach_for_offset(fb, w.offset_at_reach_max_rad - 0.01).ok());
}

TEST(FourBar, OffsetFallsStrictlyWithReachAndRoundTrips) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  double previous = 10.0;
  for (int i = 0; i <= 1000; ++i) {
    const double reach = w.reach_min_m + (w.reach_max_m - w.reach_min_m) * i / 1000.0;
    auto e = offset_for_reach(fb, reach);
    ASSERT_TRUE(e.ok()) << reach;
    if (i > 0) {
      EXPECT_LT(*e, previous) << reach;
    }
    previous = *e;
    auto back = reach_for_offset(fb, *e);
    ASSERT_TRUE(back.ok());
    // The ends are stationary points of e(reach): there the reach is fixed only to about
    // the square root of the offset's rounding.
    const bool near_end = i < 3 || i > 997;
    EXPECT_NEAR(*back, reach, near_end ? 1e-7 : 1e-11) << reach;
  }
  EXPECT_NEAR(*offset_for_reach(fb, w.reach_min_m), w.offset_at_reach_min_rad, 1e-12);
  EXPECT_NEAR(*offset_for_reach(fb, w.reach_max_m), w.offset_at_reach_max_rad, 1e-12);
}

TEST(FourBar, ArcsAreSpacedAroundTheWheel) {
  const FourBar fb = table_v();
  const HubAngles hubs{0.2, 0.2 + 0.6};
  auto first = arc_fk(fb, 5, 0, hubs);
  ASSERT_TRUE(first.ok());
  for (int k = 1; k < 5; ++k) {
    auto j = arc_fk(fb, 5, k, hubs);
    ASSERT_TRUE(j.ok());
    EXPECT_NEAR(norm(j->P), norm(first->P), 1e-12);
    EXPECT_NEAR(std::remainder(angle_between(first->P, j->P) - 2 * kPi * k / 5, 2 * kPi), 0.0,
                1e-12);
    EXPECT_NEAR(std::remainder(angle_between(first->A, j->A) - 2 * kPi * k / 5, 2 * kPi), 0.0,
                1e-12);
  }
  EXPECT_FALSE(arc_fk(fb, 5, 5, hubs).ok());
  EXPECT_FALSE(arc_fk(fb, 5, -1, hubs).ok());
}

TEST(FourBar, OffsetIsTakenModuloATurn) {
  // Hinge angles that wrap at +/- pi must describe the same linkage.
  const FourBar fb = table_v();
  auto a = arc_fk(fb, HubAngles{3.0, 3.5});
  auto b = arc_fk(fb, HubAngles{3.0 - 2 * kPi, 3.5});
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_NEAR(dist(a->P, b->P), 0.0, 1e-12);
}

TEST(FourBar, RollingOffsetFoldsTheTipsOntoThePivotCircle) {
  const FourBar fb = table_v();
  const double e = rolling_offset_rad(fb);
  auto reach = reach_for_offset(fb, e);
  ASSERT_TRUE(reach.ok());
  EXPECT_NEAR(*reach, fb.DA_m, 1e-9);
  // Triangle D-A-P is isosceles (DA = DP): cos of the angle at A is AP / (2 DA).
  auto j = arc_fk(fb, HubAngles{0.0, e});
  ASSERT_TRUE(j.ok());
  const double at_a = std::fabs(angle_between(sub(Vec2{}, j->A), sub(j->P, j->A)));
  EXPECT_NEAR(std::cos(at_a), fb.AP_m / (2 * fb.DA_m), 1e-9);
}

TEST(FourBar, AllPublishedWheelsHaveAWorkingBranch) {
  const auto robots = std::filesystem::path(WHEG_ASSET_DIR) / "robots";
  for (const char* name : {"wheg5-paper.json", "wheg5-repo.json"}) {
    auto robot = load_robot_description(robots / name);
    ASSERT_TRUE(robot.ok()) << name << ": " << robot.error().describe();
    for (const auto& wheel : robot->wheels) {
      const auto s = validate_four_bar(wheel.four_bar);
      EXPECT_TRUE(s.ok()) << name << " " << wheel.name << ": "
                          << (s.ok() ? "" : s.error().describe());
      // Round trip on this wheel too (its range may end at DA + AP rather than the toggle).
      const auto w = working_range(wheel.four_bar);
      EXPECT_LE(w.reach_max_m, wheel.four_bar.DA_m + wheel.four_bar.AP_m + 1e-15);
      for (int i = 0; i <= 20; ++i) {
        const double reach = w.reach_min_m + (w.reach_max_m - w.reach_min_m) * i / 20.0;
        const Vec2 p{0.3 * reach, -std::sqrt(0.91) * reach};
        auto hubs = arc_ik(wheel.four_bar, p);
        ASSERT_TRUE(hubs.ok());
        auto j = arc_fk(wheel.four_bar, *hubs);
        ASSERT_TRUE(j.ok());
        EXPECT_LT(dist(j->P, p), 1e-8);
      }
    }
  }
}

TEST(FourBar, ALinkageThatCannotCloseIsRejected) {
  FourBar fb = table_v();
  fb.CB_m = 0.005;  // far too short to reach from the inner hub to the arc
  EXPECT_FALSE(validate_four_bar(fb).ok());
}

}  // namespace
}  // namespace wheg::kin
