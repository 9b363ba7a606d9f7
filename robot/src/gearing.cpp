// Hub angles <-> shaft angles <-> motor turns. Every map is linear (no offsets), so the
// same functions carry rates.

#include <cassert>
#include <numbers>

#include <wheg/robot/gearing.hpp>

namespace wheg::kin {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Carrier = (N_S sun + N_R ring) / (N_S + N_R) with the ring on the outer hub, so
// sun - ring = (N_S + N_R) / N_S (carrier - ring).
double sun_per_carrier(const Planetary& p) {
  return static_cast<double>(p.sun_teeth + p.ring_teeth) / p.sun_teeth;
}

}  // namespace

double inner_shaft_from_hubs(const Planetary& planetary, double outer_rad, double inner_rad) {
  if (!planetary.present) return inner_rad;
  return outer_rad + sun_per_carrier(planetary) * (inner_rad - outer_rad);
}

double inner_hub_from_shafts(const Planetary& planetary, double outer_rad, double sun_rad) {
  if (!planetary.present) return sun_rad;
  return outer_rad + (sun_rad - outer_rad) / sun_per_carrier(planetary);
}

std::array<double, kHubCount> motor_turns_from_hubs(const RobotDescription& robot,
                                                    const std::array<double, kHubCount>& hub) {
  std::array<double, kHubCount> turns{};
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& m = robot.wheels[w];
    const double outer_shaft = hub[outer_hub(w)];
    const double inner_shaft =
        inner_shaft_from_hubs(robot.planetary, hub[outer_hub(w)], hub[inner_hub(w)]);
    turns[outer_hub(w)] = m.outer_axis.direction * m.outer_axis.belt_ratio * outer_shaft / kTwoPi;
    turns[inner_hub(w)] = m.inner_axis.direction * m.inner_axis.belt_ratio * inner_shaft / kTwoPi;
  }
  return turns;
}

std::array<double, kHubCount> hubs_from_motor_turns(const RobotDescription& robot,
                                                    const std::array<double, kHubCount>& turns) {
  std::array<double, kHubCount> hub{};
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& m = robot.wheels[w];
    const double outer_shaft =
        kTwoPi * turns[outer_hub(w)] / (m.outer_axis.direction * m.outer_axis.belt_ratio);
    const double inner_shaft =
        kTwoPi * turns[inner_hub(w)] / (m.inner_axis.direction * m.inner_axis.belt_ratio);
    hub[outer_hub(w)] = outer_shaft;
    hub[inner_hub(w)] = inner_hub_from_shafts(robot.planetary, outer_shaft, inner_shaft);
  }
  return hub;
}

SideRates differential_drive(double v_m_s, double w_rad_s, double half_track_m,
                             double rolling_radius_m) {
  assert(rolling_radius_m > 0.0 && "differential_drive: rolling radius must be > 0");
  return {(v_m_s - w_rad_s * half_track_m) / rolling_radius_m,
          (v_m_s + w_rad_s * half_track_m) / rolling_radius_m};
}

}  // namespace wheg::kin
