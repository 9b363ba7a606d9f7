#include <numbers>

#include <wheg/engine/drivetrain.hpp>
#include <wheg/robot/gearing.hpp>

namespace wheg::engine {

Drivetrain::Drivetrain(const RobotDescription& robot) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // The gearing is linear: probe it with unit hub angles to get the Jacobian columns.
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    auto& j = wheels_[w].motor_per_hub;
    for (std::size_t col = 0; col < 2; ++col) {
      std::array<double, kHubCount> hub{};
      hub[col == 0 ? outer_hub(w) : inner_hub(w)] = 1.0;
      const auto turns = kin::motor_turns_from_hubs(robot, hub);
      j[0][col] = kTwoPi * turns[outer_hub(w)];
      j[1][col] = kTwoPi * turns[inner_hub(w)];
    }
    // I_r J^T J in (phi_O, phi_I), then in (theta, e) with phi_O = theta, phi_I = theta + e.
    const double ir = robot.motor.rotor_inertia_kg_m2;
    const double m_oo = ir * (j[0][0] * j[0][0] + j[1][0] * j[1][0]);
    const double m_oi = ir * (j[0][0] * j[0][1] + j[1][0] * j[1][1]);
    const double m_ii = ir * (j[0][1] * j[0][1] + j[1][1] * j[1][1]);
    wheels_[w].rolling_kg_m2 = m_oo + 2.0 * m_oi + m_ii;
    wheels_[w].cross_kg_m2 = m_oi + m_ii;
    wheels_[w].offset_kg_m2 = m_ii;
  }
}

std::array<double, kHubCount> Drivetrain::motor_from_hub(
    const std::array<double, kHubCount>& hub) const {
  std::array<double, kHubCount> motor{};
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& j = wheels_[w].motor_per_hub;
    const double o = hub[outer_hub(w)];
    const double i = hub[inner_hub(w)];
    motor[outer_hub(w)] = j[0][0] * o + j[0][1] * i;
    motor[inner_hub(w)] = j[1][0] * o + j[1][1] * i;
  }
  return motor;
}

std::array<double, kHubCount> Drivetrain::hub_from_motor_torque(
    const std::array<double, kHubCount>& motor_nm) const {
  std::array<double, kHubCount> hub{};
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& j = wheels_[w].motor_per_hub;
    const double to = motor_nm[outer_hub(w)];
    const double ti = motor_nm[inner_hub(w)];
    hub[outer_hub(w)] = j[0][0] * to + j[1][0] * ti;
    hub[inner_hub(w)] = j[0][1] * to + j[1][1] * ti;
  }
  return hub;
}

}  // namespace wheg::engine
