#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {
namespace {

constexpr double kPi = std::numbers::pi;

FourBar table_v() {
  auto robot = default_robot_description();
  EXPECT_TRUE(robot.ok());
  return robot->wheels[0].four_bar;
}

TEST(Height, RangeKeepsTheWholeStanceReachable) {
  const FourBar fb = table_v();
  const auto w = working_range(fb);
  const auto r = height_range(fb, 5);
  // Tip straight below at the lowest height, stance ends at full reach at the highest.
  EXPECT_NEAR(r.min_m - fb.tip_radius_m, w.reach_min_m, 1e-15);
  EXPECT_NEAR((r.max_m - fb.tip_radius_m) / std::cos(kPi / 5), w.reach_max_m, 1e-15);
  auto lo = extension_for_height(fb, 5, r.min_m);
  auto hi = extension_for_height(fb, 5, r.max_m);
  ASSERT_TRUE(lo.ok());
  ASSERT_TRUE(hi.ok());
  EXPECT_NEAR(lo->offset_below_rad, w.offset_at_reach_min_rad, 1e-12);
  EXPECT_NEAR(hi->offset_at_max_extension_rad, w.offset_at_reach_max_rad, 1e-9);
  // More arcs: a narrower stance, so a higher top height.
  EXPECT_GT(height_range(fb, 8).max_m, r.max_m);
  EXPECT_GT(height_range(fb, 2).min_m, height_range(fb, 2).max_m);  // no stance on 2 arcs
}

TEST(Height, HeightsOutsideTheRangeAreRefusedWithTheRange) {
  const FourBar fb = table_v();
  const auto r = height_range(fb, 5);
  for (double h : {0.0, 0.03, r.min_m - 1e-6, r.max_m + 1e-6, 0.2, std::nan("")}) {
    auto x = extension_for_height(fb, 5, h);
    ASSERT_FALSE(x.ok()) << h;
    EXPECT_NE(x.error().message.find("outside the range [0.0452335, 0.110966] m"),
              std::string::npos)
        << x.error().message;
    EXPECT_FALSE(offset_trajectory(fb, 5, h, 11).ok());
  }
  EXPECT_FALSE(extension_for_height(fb, 2, 0.08).ok());
  EXPECT_FALSE(offset_trajectory(fb, 5, 0.1, 1).ok());
}

TEST(Height, ExtensionAtTenCentimetresMatchesItsTrajectory) {
  const FourBar fb = table_v();
  const double h = 0.10;
  auto x = extension_for_height(fb, 5, h);
  ASSERT_TRUE(x.ok()) << x.error().describe();
  EXPECT_DOUBLE_EQ(x->height_m, h);
  EXPECT_DOUBLE_EQ(x->stance_half_angle_rad, kPi / 5);
  EXPECT_DOUBLE_EQ(x->amplitude_rad, x->offset_at_max_extension_rad - x->offset_below_rad);
  EXPECT_LT(x->amplitude_rad, 0.0);  // the offset falls as the tip moves out

  auto traj = offset_trajectory(fb, 5, h, 101);
  ASSERT_TRUE(traj.ok());
  ASSERT_EQ(traj->size(), 101u);
  const auto& first = traj->front();
  const auto& mid = (*traj)[50];
  const auto& last = traj->back();
  EXPECT_NEAR(first.tip_angle_rad, -kPi / 5, 1e-15);
  EXPECT_NEAR(last.tip_angle_rad, kPi / 5, 1e-15);
  EXPECT_NEAR(mid.tip_angle_rad, 0.0, 1e-15);
  EXPECT_NEAR(first.hubs.offset_rad(), x->offset_at_max_extension_rad, 1e-12);
  EXPECT_NEAR(last.hubs.offset_rad(), x->offset_at_max_extension_rad, 1e-12);
  EXPECT_NEAR(mid.hubs.offset_rad(), x->offset_below_rad, 1e-12);
  for (std::size_t i = 0; i < traj->size(); ++i) {
    const auto& s = (*traj)[i];
    SCOPED_TRACE(i);
    // On the ground line, at its tip angle, and the hubs really put the tip there.
    EXPECT_NEAR(s.tip_m.y, -(h - fb.tip_radius_m), 1e-15);
    EXPECT_NEAR(std::atan2(s.tip_m.x, -s.tip_m.y), s.tip_angle_rad, 1e-12);
    auto j = arc_fk(fb, s.hubs);
    ASSERT_TRUE(j.ok());
    EXPECT_NEAR(j->P.x, s.tip_m.x, 1e-9);
    EXPECT_NEAR(j->P.y, s.tip_m.y, 1e-9);
    // The extremes of the (inverted) U: offset_below is the top, X the bottom.
    EXPECT_LE(s.hubs.offset_rad(), x->offset_below_rad + 1e-12);
    EXPECT_GE(s.hubs.offset_rad(), x->offset_at_max_extension_rad - 1e-12);
    // Symmetric about straight below, rising then falling.
    EXPECT_NEAR(s.hubs.offset_rad(), (*traj)[100 - i].hubs.offset_rad(), 1e-9);
    if (i > 0 && i <= 50) {
      EXPECT_GT(s.hubs.offset_rad(), (*traj)[i - 1].hubs.offset_rad());
    }
    if (i > 50) {
      EXPECT_LT(s.hubs.offset_rad(), (*traj)[i - 1].hubs.offset_rad());
    }
    // Rolling forward: the tip passes from the front (x < 0) to the rear.
    if (i > 0) {
      EXPECT_GT(s.tip_m.x, (*traj)[i - 1].tip_m.x);
    }
  }
}

TEST(Height, HigherWheelCentreNeedsLessOffset) {
  const FourBar fb = table_v();
  const auto r = height_range(fb, 5);
  double previous_x = 10.0;
  double previous_below = 10.0;
  for (int i = 0; i <= 50; ++i) {
    const double h = r.min_m + (r.max_m - r.min_m) * i / 50.0;
    auto x = extension_for_height(fb, 5, h);
    ASSERT_TRUE(x.ok()) << h;
    EXPECT_LT(x->offset_at_max_extension_rad, previous_x);
    EXPECT_LT(x->offset_below_rad, previous_below);
    EXPECT_LT(x->amplitude_rad, 0.0);
    previous_x = x->offset_at_max_extension_rad;
    previous_below = x->offset_below_rad;
  }
}

}  // namespace
}  // namespace wheg::kin
