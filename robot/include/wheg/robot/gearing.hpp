#pragma once
// Hub angles <-> motor turns for the eight axes, and the differential-drive map.

#include <array>

#include <wheg/core/robot_state.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {

// Shaft angle from four-bar hub angles: the outer shaft turns with the outer hub; with a
// planetary stage the inner shaft (sun) turns phi_O + (N_S + N_R) / N_S * (phi_I - phi_O).
double inner_shaft_from_hubs(const Planetary& planetary, double outer_rad, double inner_rad);
double inner_hub_from_shafts(const Planetary& planetary, double outer_rad, double sun_rad);

// All eight axes in hub order (2i outer, 2i+1 inner): hub angles [rad] -> motor turns
// [rev] through the planetary stage, the belt stages and the direction sign. Linear, so the
// same map takes rates [rad/s] to [rev/s].
std::array<double, kHubCount> motor_turns_from_hubs(const RobotDescription& robot,
                                                    const std::array<double, kHubCount>& hub);
std::array<double, kHubCount> hubs_from_motor_turns(const RobotDescription& robot,
                                                    const std::array<double, kHubCount>& turns);

// Differential drive: wheel rates [rad/s] for chassis speed v [m/s] and yaw rate w [rad/s]
// with an effective rolling radius [m]. Left side v - w L1, right side v + w L1, L1 half
// the track width.
struct SideRates {
  double left_rad_s = 0.0;
  double right_rad_s = 0.0;
};
SideRates differential_drive(double v_m_s, double w_rad_s, double half_track_m,
                             double rolling_radius_m);

}  // namespace wheg::kin
