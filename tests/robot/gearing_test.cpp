#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include <wheg/robot/gearing.hpp>

namespace wheg::kin {
namespace {

Planetary paper_planetary() {
  Planetary p;
  p.present = true;  // 24 / 29 / 82 teeth by default (facts.md 3.4)
  return p;
}

TEST(Gearing, PlanetaryRatioIsFourPointFourOneSeven) {
  const Planetary p = paper_planetary();
  ASSERT_EQ(p.sun_teeth + 2 * p.planet_teeth, p.ring_teeth);
  // Outer hub held: the sun turns (24 + 82) / 24 times the carrier.
  EXPECT_NEAR(inner_shaft_from_hubs(p, 0.0, 1.0), 106.0 / 24.0, 1e-12);
  EXPECT_NEAR(inner_shaft_from_hubs(p, 0.0, 1.0), 4.417, 5e-4);
  EXPECT_NEAR(inner_hub_from_shafts(p, 0.0, 106.0 / 24.0), 1.0, 1e-12);
}

TEST(Gearing, RigidRotationTurnsEverythingTogether) {
  // With no hub offset the gear has no relative motion: sun, ring and carrier turn as one.
  const Planetary p = paper_planetary();
  for (double a : {-3.0, -0.2, 0.0, 0.7, 12.5}) {
    EXPECT_NEAR(inner_shaft_from_hubs(p, a, a), a, 1e-12);
    EXPECT_NEAR(inner_hub_from_shafts(p, a, a), a, 1e-12);
  }
}

TEST(Gearing, CarrierIsTheToothWeightedMeanOfSunAndRing) {
  const Planetary p = paper_planetary();
  for (double ring : {-1.0, 0.0, 0.4}) {
    for (double sun : {-2.0, 0.3, 5.0}) {
      const double carrier = (24.0 * sun + 82.0 * ring) / (24.0 + 82.0);
      EXPECT_NEAR(inner_hub_from_shafts(p, ring, sun), carrier, 1e-12);
      EXPECT_NEAR(inner_shaft_from_hubs(p, ring, carrier), sun, 1e-12);
    }
  }
}

TEST(Gearing, WithoutPlanetaryTheInnerShaftIsTheInnerHub) {
  Planetary none;
  none.present = false;
  EXPECT_DOUBLE_EQ(inner_shaft_from_hubs(none, 0.3, 1.1), 1.1);
  EXPECT_DOUBLE_EQ(inner_hub_from_shafts(none, 0.3, 1.1), 1.1);
}

RobotDescription two_kinds_of_axis() {
  RobotDescription r;
  r.planetary = paper_planetary();
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    r.wheels[w].outer_axis = AxisDrive{static_cast<int>(10 + 2 * w), 9.0, w % 2 ? -1 : 1};
    r.wheels[w].inner_axis = AxisDrive{static_cast<int>(11 + 2 * w), 160.0 / 30.0, w % 2 ? -1 : 1};
  }
  return r;
}

TEST(Gearing, MotorTurnsFollowBeltRatioAndDirection) {
  const RobotDescription r = two_kinds_of_axis();
  std::array<double, kHubCount> hub{};
  hub[outer_hub(1)] = 2.0 * std::numbers::pi;  // one outer-hub turn of a right wheel
  hub[inner_hub(1)] = 2.0 * std::numbers::pi;  // carrier with it: no offset
  const auto turns = motor_turns_from_hubs(r, hub);
  EXPECT_NEAR(turns[outer_hub(1)], -9.0, 1e-12);
  EXPECT_NEAR(turns[inner_hub(1)], -160.0 / 30.0, 1e-12);  // the sun turns once too
  for (std::size_t w : {0u, 2u, 3u}) {
    EXPECT_EQ(turns[outer_hub(w)], 0.0);
    EXPECT_EQ(turns[inner_hub(w)], 0.0);
  }
  // An offset alone moves only the inner motor, by the planetary ratio.
  hub = {};
  hub[inner_hub(2)] = 2.0 * std::numbers::pi;
  const auto offset_turns = motor_turns_from_hubs(r, hub);
  EXPECT_EQ(offset_turns[outer_hub(2)], 0.0);
  EXPECT_NEAR(offset_turns[inner_hub(2)], 160.0 / 30.0 * 106.0 / 24.0, 1e-12);
}

TEST(Gearing, MotorTurnsRoundTrip) {
  const RobotDescription r = two_kinds_of_axis();
  std::array<double, kHubCount> hub{};
  for (std::size_t i = 0; i < kHubCount; ++i) hub[i] = 0.37 * static_cast<double>(i) - 1.1;
  const auto back = hubs_from_motor_turns(r, motor_turns_from_hubs(r, hub));
  for (std::size_t i = 0; i < kHubCount; ++i) EXPECT_NEAR(back[i], hub[i], 1e-12) << i;
}

TEST(Gearing, DifferentialDriveFollowsAPathOfRadiusVOverW) {
  const double half_track = 0.5131 / 2.0;
  const double radius = 0.1;
  for (double v : {0.2, 0.5, -0.3}) {
    for (double w : {0.2, -0.5, 1.0}) {
      const auto s = differential_drive(v, w, half_track, radius);
      const double v_left = s.left_rad_s * radius;
      const double v_right = s.right_rad_s * radius;
      // Rigid-body motion of the axle: centre speed, yaw rate, turning radius.
      EXPECT_NEAR(0.5 * (v_left + v_right), v, 1e-12);
      EXPECT_NEAR((v_right - v_left) / (2.0 * half_track), w, 1e-12);
      EXPECT_NEAR(v_left / w, v / w - half_track, 1e-12);  // left wheel on the inside for w > 0
      EXPECT_NEAR(v_right / w, v / w + half_track, 1e-12);
    }
  }
  const auto straight = differential_drive(0.4, 0.0, half_track, radius);
  EXPECT_DOUBLE_EQ(straight.left_rad_s, straight.right_rad_s);
  EXPECT_NEAR(straight.left_rad_s, 4.0, 1e-12);
  const auto spin = differential_drive(0.0, 1.0, half_track, radius);
  EXPECT_DOUBLE_EQ(spin.left_rad_s, -spin.right_rad_s);
}

}  // namespace
}  // namespace wheg::kin
