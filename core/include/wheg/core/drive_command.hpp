#pragma once
// The operator's command: differential-drive velocities plus the wheel-centre height.

#include <optional>
#include <string>
#include <string_view>

namespace wheg {

// rolling: arcs collapsed, the wheel is (nearly) round.
// legged: arcs extended, the CPG modulates the extension once per step.
enum class WheelMode { rolling = 0, legged = 1 };

constexpr std::string_view to_string(WheelMode mode) {
  return mode == WheelMode::rolling ? "rolling" : "legged";
}

inline std::optional<WheelMode> parse_wheel_mode(std::string_view text) {
  if (text == "rolling") return WheelMode::rolling;
  if (text == "legged") return WheelMode::legged;
  return std::nullopt;
}

struct DriveCommand {
  double v_m_s = 0.0;    // forward speed of the chassis
  double w_rad_s = 0.0;  // yaw rate, positive counter-clockwise seen from above
  double h_m = 0.10;     // wheel-centre height above the ground
  WheelMode mode = WheelMode::legged;
  bool operator==(const DriveCommand&) const = default;
};

}  // namespace wheg
