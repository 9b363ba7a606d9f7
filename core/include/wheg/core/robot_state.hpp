#pragma once
// Plain value types exchanged once per control tick. Copyable, comparable, loggable.

#include <array>
#include <cstddef>

namespace wheg {

inline constexpr std::size_t kWheelCount = 4;
inline constexpr std::size_t kHubCount = 2 * kWheelCount;

// Wheel order everywhere: 0 front-left, 1 front-right, 2 rear-left, 3 rear-right.
// Hub order: wheel i owns hub 2i (outer hub, phi_O) and hub 2i+1 (inner hub or planet
// carrier, phi_I). The hub offset of wheel i is e_i = phi_I - phi_O (facts.md 3.6).
constexpr std::size_t outer_hub(std::size_t wheel) {
  return 2 * wheel;
}
constexpr std::size_t inner_hub(std::size_t wheel) {
  return 2 * wheel + 1;
}
constexpr bool is_left_wheel(std::size_t wheel) {
  return wheel % 2 == 0;
}

struct HubState {
  double pos_rad = 0.0;    // hub angle about the wheel axle, positive rolls the robot forward
  double vel_rad_s = 0.0;  // hub rate
  bool operator==(const HubState&) const = default;
};

// Pose of the chassis in the world frame (z up, x forward at start).
struct BodyPose {
  std::array<double, 3> p_world_body_m{0.0, 0.0, 0.0};
  std::array<double, 4> q_world_body{1.0, 0.0, 0.0, 0.0};  // unit quaternion w, x, y, z
  bool operator==(const BodyPose&) const = default;
};

struct RobotState {
  double t_s = 0.0;
  std::array<HubState, kHubCount> hubs{};
  bool has_body_pose = false;  // true where a pose source exists (simulation, motion capture)
  BodyPose body_pose{};
  bool operator==(const RobotState&) const = default;
};

// What the controller asks of the eight hubs: a position target and a rate feed-forward.
struct HubTargets {
  std::array<double, kHubCount> pos_rad{};
  std::array<double, kHubCount> vel_rad_s{};
  bool operator==(const HubTargets&) const = default;
};

}  // namespace wheg
