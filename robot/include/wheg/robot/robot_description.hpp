#pragma once
// The robot as an immutable value: geometry, masses, gearing and motor limits.
// Loaded from assets/robots/*.json; see docs/robots.md for every field.

#include <array>
#include <filesystem>
#include <optional>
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

// A sprung vertical slider between the chassis and a wheel module (docs/robots.md): the
// module (its drive box and the wheel) moves along the chassis' z between a bump stop (wheel
// up, at p_body_wheel_m) and a droop stop stroke_m below it.
struct Suspension {
  double stroke_m = 0.0;       // bump stop to droop stop
  double neutral_m = 0.0;      // the spring is relaxed this far below the bump stop
  double stiffness_n_m = 0.0;  // spring
  double damping_n_s_m = 0.0;  // damper, on the slider's rate
  bool bump_stop = true;       // false: nothing but the spring above the droop stop
  bool operator==(const Suspension&) const = default;
};

struct WheelModule {
  std::string name;
  std::array<double, 3> p_body_wheel_m{};  // wheel centre in the chassis frame (bump stop)
  int n_arcs = 5;
  FourBar four_bar{};
  double outer_hub_mass_kg = 0.0;
  double inner_hub_mass_kg = 0.0;
  double arc_mass_kg = 0.0;        // each arc
  double drive_box_mass_kg = 0.0;  // carried on the suspension's slider (0 without one)
  std::optional<Suspension> suspension;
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
  // What the wheel modules' sliders carry: the chassis (their drive boxes and wheels hang
  // below the sliders).
  double sprung_mass_kg() const { return chassis.mass_kg; }
  double half_track_m() const { return 0.5 * track_width_m; }
  bool operator==(const RobotDescription&) const = default;
};

// Where a slider rests under a static load on level ground, from the spring and the stops.
struct SuspensionRest {
  enum class On { bump_stop, spring, droop_stop };
  On on = On::spring;
  double load_n = 0.0;           // what the slider carries
  double travel_m = 0.0;         // below the bump stop, in [0, stroke_m] (< 0: nothing holds it)
  double spring_travel_m = 0.0;  // where the spring alone would put it (may lie past a stop)
  double stop_load_n = 0.0;      // what the stop carries (0 on the spring)
};
SuspensionRest suspension_rest(const Suspension& s, double load_n);

// The static load on one slider: a quarter of the sprung weight (the wheel rectangle is
// centred on the chassis' centre of mass) at standard gravity.
double suspension_load_n(const RobotDescription& robot);
inline constexpr double kStandardGravity_m_s2 = 9.81;

// Parses and validates; every error names the JSON path and the allowed range.
Expected<RobotDescription> parse_robot_description(std::string_view json_text);
Expected<RobotDescription> load_robot_description(const std::filesystem::path& file);

// The paper's prototype (assets/robots/wheg5-paper.json), compiled into the binary.
std::string_view default_robot_json();
Expected<RobotDescription> default_robot_description();

}  // namespace wheg
