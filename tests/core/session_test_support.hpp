#pragma once
// Small helpers for tests that drive a Session from outside its loop thread.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <thread>

#include <wheg/core/controller.hpp>
#include <wheg/core/session.hpp>
#include <wheg/core/session_runner.hpp>

namespace wheg::test {

// Turns every hub at `rate_rad_s` from where it was at reset. Its state is {time since reset,
// rate}, so a reset shows as a drop to zero. With `live_params` its rate changes in place
// (set_params), else set_params is unsupported. It refuses |v| > 0.9 m/s (a controller
// fault on demand).
class RampController final : public Controller {
 public:
  RampController(double rate_rad_s, bool live_params) : rate_(rate_rad_s), live_(live_params) {}
  std::string_view name() const override { return live_ ? "ramp" : "ramp_v1"; }
  Status reset(std::uint64_t, const RobotState& state) override {
    for (std::size_t i = 0; i < kHubCount; ++i) start_[i] = state.hubs[i].pos_rad;
    state_ = {0.0, rate_};
    return {};
  }
  Status update(const ControllerInput& input, HubTargets& targets) override {
    if (input.command.v_m_s > 0.9) return Error{"too fast", "v"};
    state_[0] += input.dt_s;
    for (std::size_t i = 0; i < kHubCount; ++i) {
      targets.pos_rad[i] = start_[i] + rate_ * state_[0];
      targets.vel_rad_s[i] = rate_;
    }
    return {};
  }
  Status set_params(const ControllerParams& params) override {
    if (!live_) return Controller::set_params(params);
    rate_ = params.at("rate_rad_s");
    state_[1] = rate_;
    return {};
  }
  std::span<const std::string> state_names() const override { return names_; }
  std::span<const double> state_values() const override { return state_; }

 private:
  double rate_;
  bool live_;
  std::array<double, kHubCount> start_{};
  std::array<double, 2> state_{};
  std::array<std::string, 2> names_{"t_s", "rate_rad_s"};
};

// "ramp" (live parameters) and "ramp_v1" (none), rate_rad_s in [0, 2] rad/s, default 0.5.
inline ControllerCatalog ramp_catalog() {
  ControllerCatalog catalog;
  const ParamSpec rate{"rate_rad_s", "rad/s", "hub rate", 0.5, 0.0, 2.0};
  catalog.available = {{"ramp", "live parameters", {rate}},
                       {"ramp_v1", "no live parameters", {rate}}};
  catalog.create = [](const std::string& name,
                      const ControllerParams& params) -> Expected<std::unique_ptr<Controller>> {
    const auto it = params.find("rate_rad_s");
    const double rate_rad_s = it != params.end() ? it->second : 0.5;
    return std::unique_ptr<Controller>(
        std::make_unique<RampController>(rate_rad_s, name == "ramp"));
  };
  return catalog;
}

// Polls `done` until it holds or `timeout` passes; returns its last value.
inline bool eventually(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(3)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

inline SimAction action(SimActionKind kind, std::uint32_t steps = 1, double rate = 1.0) {
  SimAction a;
  a.kind = kind;
  a.steps = steps;
  a.rate = rate;
  return a;
}

// Whether the session's event log holds an event with this code.
inline bool has_event(const Session& s, std::string_view code) {
  for (const auto& e : s.events_after(0, 1000).events) {
    if (e.code == code) return true;
  }
  return false;
}

}  // namespace wheg::test
