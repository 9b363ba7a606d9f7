#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <wheg/engine/actuator.hpp>
#include <wheg/engine/drivetrain.hpp>
#include <wheg/robot/gearing.hpp>
#include <wheg/robot/robot_description.hpp>
#include <wheg/robot/statics.hpp>

// White-box: the arc statics the reduced model uses.
#include "../../engine/src/wheel_geometry.hpp"

namespace wheg::engine {
namespace {

MotorModel motor() {
  MotorModel m;
  m.torque_max_nm = 1.0;
  m.speed_max_rad_s = 250.0;
  m.pos_gain_1_s = 20.0;
  m.vel_gain_nm_s = 0.0255;
  m.vel_integrator_gain_nm = 0.0509;
  return m;
}

TEST(OdriveAxis, IdleGivesNoTorque) {
  OdriveAxis axis(motor());
  EXPECT_EQ(axis.update(1.0, 0.0, 0.001), 0.0);
  axis.enable(0.0);
  axis.idle();
  EXPECT_EQ(axis.update(1.0, 0.0, 0.001), 0.0);
}

TEST(OdriveAxis, CascadeFollowsTheFirmware) {
  OdriveAxis axis(motor());
  axis.enable(0.0);
  axis.set_input(0.1, 2.0);
  // vel_sp = 20 * (0.1 - 0) + 2 = 4 rad/s; torque = 0.0255 * (4 - 1) + 0 (integrator).
  EXPECT_NEAR(axis.update(0.0, 1.0, 0.001), 0.0255 * 3.0, 1e-15);
  EXPECT_NEAR(axis.integrator_nm(), 0.0509 * 3.0 * 0.001, 1e-15);
  EXPECT_NEAR(axis.update(0.0, 1.0, 0.001), 0.0255 * 3.0 + 0.0509 * 3.0 * 0.001, 1e-15);
}

TEST(OdriveAxis, LimitsSpeedAndTorqueWithoutWindup) {
  OdriveAxis axis(motor());
  axis.enable(0.0);
  axis.set_input(1000.0, 0.0);  // vel_sp clamps at 250 rad/s
  EXPECT_DOUBLE_EQ(axis.update(0.0, 0.0, 0.001), 1.0);
  EXPECT_TRUE(axis.torque_limited());
  EXPECT_EQ(axis.integrator_nm(), 0.0);  // no integration while limited
  axis.set_input(-1000.0, 0.0);
  EXPECT_DOUBLE_EQ(axis.update(0.0, 0.0, 0.001), -1.0);
  axis.set_input(0.0, 0.0);
  EXPECT_NEAR(axis.update(0.0, 0.0, 0.001), 0.0, 1e-15);
  EXPECT_FALSE(axis.torque_limited());
}

TEST(Drivetrain, MatchesTheGearing) {
  auto robot = default_robot_description();
  ASSERT_TRUE(robot.ok());
  const Drivetrain dt(*robot);
  std::array<double, kHubCount> hub{};
  for (std::size_t i = 0; i < kHubCount; ++i) hub[i] = 0.3 * static_cast<double>(i) - 1.0;
  const auto turns = kin::motor_turns_from_hubs(*robot, hub);
  const auto motor_rad = dt.motor_from_hub(hub);
  for (std::size_t i = 0; i < kHubCount; ++i) {
    EXPECT_NEAR(motor_rad[i], 2.0 * std::numbers::pi * turns[i], 1e-12);
  }
  // Virtual work: motor torques times motor rates equal hub torques times hub rates.
  std::array<double, kHubCount> tau{};
  for (std::size_t i = 0; i < kHubCount; ++i) tau[i] = 0.1 * static_cast<double>(i) - 0.35;
  const auto q = dt.hub_from_motor_torque(tau);
  double motor_power = 0.0;
  double hub_power = 0.0;
  for (std::size_t i = 0; i < kHubCount; ++i) {
    motor_power += tau[i] * motor_rad[i];
    hub_power += q[i] * hub[i];
  }
  EXPECT_NEAR(motor_power, hub_power, 1e-9);
}

TEST(Drivetrain, ReflectedRotorInertia) {
  auto robot = default_robot_description();
  ASSERT_TRUE(robot.ok());
  const Drivetrain dt(*robot);
  // 9:1 belts; the sun turns phi_O + k (phi_I - phi_O), k = (24 + 82) / 24.
  const double ir = robot->motor.rotor_inertia_kg_m2;
  const double k = 106.0 / 24.0;
  const auto& w = dt.wheel(0);
  EXPECT_NEAR(w.rolling_kg_m2, 81.0 * ir * 2.0, 1e-12);  // both rotors at 9x the wheel
  EXPECT_NEAR(w.cross_kg_m2, 81.0 * ir * k, 1e-12);
  EXPECT_NEAR(w.offset_kg_m2, 81.0 * ir * k * k, 1e-12);
  // Mirrored motors reflect the same inertia.
  EXPECT_NEAR(dt.wheel(1).rolling_kg_m2, w.rolling_kg_m2, 1e-15);
}

TEST(ArcStatics, InnerHubTorqueAgreesWithTheQuasiStaticModel) {
  auto robot = default_robot_description();
  ASSERT_TRUE(robot.ok());
  const FourBar& fb = robot->wheels[0].four_bar;
  for (double e : {0.0, 0.4, 0.8, 1.05}) {
    auto j = kin::arc_fk(fb, kin::HubAngles{0.3, 0.3 + e});
    ASSERT_TRUE(j.ok());
    for (const kin::Vec2 f : {kin::Vec2{0.0, 20.0}, kin::Vec2{5.0, 10.0}, kin::Vec2{-3.0, 1.0}}) {
      auto ref = kin::hub_torques(fb, j->P, f);
      ASSERT_TRUE(ref.ok()) << ref.error().describe();
      EXPECT_NEAR(detail::inner_hub_torque(*j, j->P, f), ref->inner_nm, 1e-9) << e;
    }
  }
}

}  // namespace
}  // namespace wheg::engine
