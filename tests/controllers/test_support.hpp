#pragma once
// Helpers for the controller tests: the built-in registry, and an offline run with the
// targets fed back as the measured hubs (as `wheg cpg` does).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <wheg/controllers/host.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>

namespace wheg::test {

inline constexpr double kPi = std::numbers::pi;

inline const RobotDescription& paper_robot() {
  static const RobotDescription robot = *default_robot_description();
  return robot;
}

inline const controllers::Registry& builtin_registry() {
  static const controllers::Registry registry = controllers::Registry::scan({WHEG_PLUGIN_DIR});
  return registry;
}

inline std::unique_ptr<Controller> make(const std::string& name,
                                        const ControllerParams& params = {}) {
  auto c = builtin_registry().create(name, paper_robot(), params);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().describe());
  return c.ok() ? std::move(c).value() : nullptr;
}

// Hubs as the paper's trials start: arcs collapsed, every hub at zero.
inline RobotState collapsed_start() {
  RobotState s;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    s.hubs[inner_hub(i)].pos_rad = kin::rolling_offset_rad(paper_robot().wheels[i].four_bar);
  }
  return s;
}

struct Sample {
  HubTargets targets;
  std::vector<double> state;
};

struct Trace {
  std::vector<Sample> samples;
  std::vector<std::string> names;
  Status status;
  double dt_s = 0.02;

  std::size_t index(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    ADD_FAILURE() << "no state " << name;
    return 0;
  }
  double value(std::size_t tick, const std::string& name) const {
    return samples[tick].state[index(name)];
  }
  // Mean outer-hub rate of `wheel` over the last `window_s`.
  double wheel_rate(std::size_t wheel, double window_s) const {
    const auto n = static_cast<std::size_t>(std::llround(window_s / dt_s));
    const auto& last = samples.back().targets.pos_rad[outer_hub(wheel)];
    const auto& first = samples[samples.size() - 1 - n].targets.pos_rad[outer_hub(wheel)];
    return (last - first) / (static_cast<double>(n) * dt_s);
  }
  // Mean rate of the phase state of `wheel` over the last `window_s`.
  double phase_rate(std::size_t wheel, double window_s) const {
    const auto n = static_cast<std::size_t>(std::llround(window_s / dt_s));
    const std::string name = "phase_" + std::to_string(wheel) + "_rad";
    return (value(samples.size() - 1, name) - value(samples.size() - 1 - n, name)) /
           (static_cast<double>(n) * dt_s);
  }
};

// A schedule of commands: each holds for its duration.
struct Segment {
  DriveCommand command;
  double duration_s;
};

inline Trace run(Controller& c, const std::vector<Segment>& schedule, double dt_s,
                 std::uint64_t seed, RobotState state = collapsed_start()) {
  Trace r;
  r.dt_s = dt_s;
  r.names.assign(c.state_names().begin(), c.state_names().end());
  r.status = c.reset(seed, state);
  if (!r.status) return r;
  for (const auto& seg : schedule) {
    const auto ticks = static_cast<std::size_t>(std::llround(seg.duration_s / dt_s));
    for (std::size_t k = 0; k < ticks; ++k) {
      Sample s;
      r.status = c.update({dt_s, seg.command, state}, s.targets);
      if (!r.status) return r;
      s.state.assign(c.state_values().begin(), c.state_values().end());
      state.t_s += dt_s;
      for (std::size_t h = 0; h < kHubCount; ++h) {
        state.hubs[h] = HubState{s.targets.pos_rad[h], s.targets.vel_rad_s[h]};
      }
      r.samples.push_back(std::move(s));
    }
  }
  return r;
}

inline Trace run(Controller& c, const DriveCommand& command, double duration_s, double dt_s = 0.02,
                 std::uint64_t seed = 1) {
  return run(c, {{command, duration_s}}, dt_s, seed);
}

inline double wrap_sym(double x, double period) {
  return x - period * std::floor(x / period + 0.5);
}

}  // namespace wheg::test
