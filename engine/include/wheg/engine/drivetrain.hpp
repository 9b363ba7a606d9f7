#pragma once
// Hub angles <-> motor angles for each wheel as a 2x2 matrix (the belt stages, the planetary
// stage and the mounting direction; from kin::motor_turns_from_hubs), and the rotor inertia
// it reflects onto the hubs.

#include <array>
#include <cstddef>

#include <wheg/core/robot_state.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

struct WheelDrivetrain {
  // Motor angle [rad] per hub angle [rad]: row 0 the outer motor, row 1 the inner motor;
  // column 0 phi_O, column 1 phi_I.
  std::array<std::array<double, 2>, 2> motor_per_hub{};
  // Rotor inertia reflected onto the wheel, I_rotor J^T J, in the coordinates
  // theta = phi_O (the wheel turning with a fixed offset) and e = phi_I - phi_O.
  // For the paper's robot (9:1 belts, k = 106/24) that is 81 I_r [[2, k], [k, k^2]]: the
  // offset is 10x heavier than the rolling. Rigid coaxial bodies can only hold
  // [[d_O + d_I, d_I], [d_I, d_I]] (+ a on e), so the models carry the rolling and the offset
  // terms exactly and the cross term up to d_I <= rolling (here 2 of k = 4.4, 45 %); see
  // articulated_model.cpp and reduced_model.cpp.
  double rolling_kg_m2 = 0.0;  // theta-theta
  double cross_kg_m2 = 0.0;    // theta-e
  double offset_kg_m2 = 0.0;   // e-e
};

class Drivetrain {
 public:
  explicit Drivetrain(const RobotDescription& robot);

  const WheelDrivetrain& wheel(std::size_t w) const { return wheels_[w]; }

  // Hub angles (or rates) [rad] -> motor angles (or rates) [rad], hub order.
  std::array<double, kHubCount> motor_from_hub(const std::array<double, kHubCount>& hub) const;
  // Motor torques [N m] -> generalized torques on (phi_O, phi_I) of each wheel: J^T tau.
  std::array<double, kHubCount> hub_from_motor_torque(
      const std::array<double, kHubCount>& motor_nm) const;

 private:
  std::array<WheelDrivetrain, kWheelCount> wheels_{};
};

}  // namespace wheg::engine
