#pragma once
// The robot as an immutable value: geometry, masses, gearing and motor limits.
// Loaded from assets/robots/*.json; see docs/robots.md for every field.

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>

namespace wheg {

// Fig. 3(b): D is the wheel centre, A the arc's pivot on the outer hub, B the pivot of the
// link on the arc, C the link's pivot on the inner hub (or planet carrier), P the tip centre.
struct FourBar {
  double AB_m = 0.0;          // arc pivot radius
  double CB_m = 0.0;          // link member
  double DC_m = 0.0;          // inner hub radius
  double DA_m = 0.0;          // outer hub radius
  double AP_m = 0.0;          // arc length, pivot to tip centre
  double tip_radius_m = 0.0;  // the tip touches the ground as a circle of this radius
  double alpha_AB_rad = 0.0;  // angle at A between AB and AP
  bool operator==(const FourBar&) const = default;
};

// Planetary stage between the inner shaft (sun) and the four-bar's inner hub (carrier);
// the ring turns with the outer hub: carrier = (N_S sun + N_R ring) / (N_S + N_R).
struct Planetary {
  bool present = false;
  int sun_teeth = 24;
  int planet_teeth = 29;
  int ring_teeth = 82;
  bool operator==(const Planetary&) const = default;
};

// One ODrive axis: motor -> belt stages -> shaft.
struct AxisDrive {
  int node_id = 0;          // CANSimple node id
  double belt_ratio = 1.0;  // motor turns per shaft turn (product of the stages)
  int direction = 1;        // +1 or -1: motor sign for a positive shaft angle
  bool operator==(const AxisDrive&) const = default;
};

struct WheelModule {
  std::string name;
  std::array<double, 3> p_body_wheel_m{};  // wheel centre in the chassis frame
  int n_arcs = 5;
  FourBar four_bar{};
  double outer_hub_mass_kg = 0.0;
  double inner_hub_mass_kg = 0.0;
  double arc_mass_kg = 0.0;  // each arc
  AxisDrive outer_axis{};
  AxisDrive inner_axis{};
  bool operator==(const WheelModule&) const = default;
};

// ODrive-style cascaded controller limits and gains, on the motor side.
struct MotorModel {
  double torque_max_nm = 0.0;           // current limit times torque constant
  double speed_max_rad_s = 0.0;         // vel_limit
  double pos_gain_1_s = 0.0;            // position loop: (rad/s) per rad of error
  double vel_gain_nm_s = 0.0;           // velocity loop: N m per rad/s of error
  double vel_integrator_gain_nm = 0.0;  // N m per rad of integrated rate error
  double rotor_inertia_kg_m2 = 0.0;
  bool operator==(const MotorModel&) const = default;
};

struct Chassis {
  double mass_kg = 0.0;
  std::array<double, 3> size_m{};  // box: length (x), width (y), height (z)
  bool operator==(const Chassis&) const = default;
};

struct RobotDescription {
  std::string name;
  std::string summary;
  std::vector<std::string> assumptions;  // what the paper does not give, and what we chose
  Chassis chassis{};
  std::array<WheelModule, kWheelCount> wheels{};
  Planetary planetary{};
  MotorModel motor{};
  double wheel_base_m = 0.0;   // front to rear wheel centres
  double track_width_m = 0.0;  // left to right wheel centres

  double total_mass_kg() const;
  double half_track_m() const { return 0.5 * track_width_m; }
  bool operator==(const RobotDescription&) const = default;
};

// Parses and validates; every error names the JSON path and the allowed range.
Expected<RobotDescription> parse_robot_description(std::string_view json_text);
Expected<RobotDescription> load_robot_description(const std::filesystem::path& file);

// The paper's prototype (assets/robots/wheg5-paper.json), compiled into the binary.
std::string_view default_robot_json();
Expected<RobotDescription> default_robot_description();

}  // namespace wheg
