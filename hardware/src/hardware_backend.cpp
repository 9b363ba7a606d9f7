#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/robot/gearing.hpp>

namespace wheg::hardware {
namespace {

namespace cs = cansimple;

constexpr std::size_t kMaxFramesPerDrain = 4096;  // bound one read(): a babbling node

// "1.0 s" for configured times, "0.32 s" for measured ones.
std::string seconds_text(double s, int decimals = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f s", decimals, s);
  return buf;
}

std::string hex8(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

}  // namespace

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::heartbeat_lost:
      return "heartbeat_lost";
    case FaultKind::estimate_lost:
      return "estimate_lost";
    case FaultKind::axis_error:
      return "axis_error";
    case FaultKind::bus_error:
      return "bus_error";
    case FaultKind::stop_request:
      return "stop_request";
    case FaultKind::bad_target:
      return "bad_target";
  }
  return "?";
}

std::string HardwareFault::describe() const {
  std::string s(to_string(kind));
  s += ": ";
  if (!axis.empty()) s += axis + ": ";
  return s + message;
}

HardwareBackend::HardwareBackend(RobotDescription robot, CanBus& bus, Clock& clock,
                                 HardwareConfig config)
    : robot_(std::move(robot)), bus_(bus), clock_(clock), config_(config) {
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    node_ids_[outer_hub(w)] = static_cast<std::uint8_t>(robot_.wheels[w].outer_axis.node_id & 0x3F);
    node_ids_[inner_hub(w)] = static_cast<std::uint8_t>(robot_.wheels[w].inner_axis.node_id & 0x3F);
  }
  if (config_.vel_limit_rev_s <= 0.0) {
    config_.vel_limit_rev_s = robot_.motor.speed_max_rad_s / (2.0 * std::numbers::pi);
  }
}

// ---- faults ------------------------------------------------------------------------------

std::optional<HardwareFault> HardwareBackend::fault() const {
  std::lock_guard lock(fault_mutex_);
  return fault_;
}

std::string HardwareBackend::fault_reason() const {
  std::lock_guard lock(fault_mutex_);
  return fault_ ? fault_->describe() : std::string();
}

void HardwareBackend::clear_fault() {
  std::lock_guard lock(fault_mutex_);
  fault_.reset();
  fault_flag_.store(false);
}

Status HardwareBackend::fault_status() const {
  std::lock_guard lock(fault_mutex_);
  if (!fault_) return {};
  return Error{fault_->describe(), "hardware"};
}

void HardwareBackend::send_idle_all(std::string* first_error) noexcept {
  try {
    for (std::size_t hub = 0; hub < kHubCount; ++hub) {
      const cs::Message m{node_ids_[hub], cs::SetAxisState{cs::axis_state::idle}};
      auto s = bus_.send(cs::encode(m, config_.firmware));
      if (!s && first_error != nullptr && first_error->empty()) *first_error = s.error().describe();
    }
  } catch (...) {
    // stop() must not throw; a failed allocation in an error message changes nothing here.
  }
}

Status HardwareBackend::trip(FaultKind kind, std::string axis, std::string message) {
  std::string idle_error;
  send_idle_all(&idle_error);
  if (!idle_error.empty()) {
    message +=
        " (IDLE could not be sent: " + idle_error + "; the boards' watchdog must stop the motors)";
  }
  {
    std::lock_guard lock(fault_mutex_);
    if (!fault_) {
      fault_ = HardwareFault{kind, std::move(axis), std::move(message),
                             ns_to_seconds(clock_.now() - t0_)};
    }
    fault_flag_.store(true);
  }
  if (phase_ == Phase::active) phase_ = Phase::stopped;
  return fault_status();
}

void HardwareBackend::emergency_stop(std::string_view reason) noexcept {
  try {
    {
      std::lock_guard lock(fault_mutex_);
      if (!fault_) {
        // No clock read here: the clock belongs to the loop thread. t_s is filled in when
        // the loop sees the fault.
        fault_ = HardwareFault{FaultKind::stop_request, "", std::string(reason), -1.0};
      }
      fault_flag_.store(true);
    }
  } catch (...) {
    fault_flag_.store(true);
  }
  send_idle_all(nullptr);
}

// ---- lifecycle ---------------------------------------------------------------------------

Status HardwareBackend::configure() {
  if (phase_ == Phase::active) return {};  // keeps what it knows of the axes
  auto axes = AxisSet::from_robot(robot_);
  if (!axes) return axes.error();
  axes_ = std::move(axes).value();
  if (!(config_.heartbeat_period_s > 0.0)) {
    return Error{"must be > 0", "hardware.heartbeat_period_s"};
  }
  if (!(config_.heartbeat_timeout_s >= min_heartbeat_timeout_s(config_.heartbeat_period_s)) ||
      !(config_.heartbeat_timeout_s <= kMaxHeartbeatTimeoutS)) {
    return Error{"must be from " +
                     seconds_text(kMinHeartbeatPeriods * config_.heartbeat_period_s, 2) +
                     " (1.5 heartbeat periods) to " + seconds_text(kMaxHeartbeatTimeoutS, 1),
                 "hardware.heartbeat_timeout_s"};
  }
  if (!(config_.activate_timeout_s > 0.0) || !(config_.poll_interval_s > 0.0)) {
    return Error{"timeouts must be > 0", "hardware.activate_timeout_s"};
  }
  if (auto e = bus_.error()) return Error{"bus failed: " + e->describe(), "hardware.bus"};
  if (phase_ == Phase::unconfigured) phase_ = Phase::configured;
  return {};
}

Status HardwareBackend::drain() {
  for (std::size_t i = 0; i < kMaxFramesPerDrain; ++i) {
    auto r = bus_.receive(Nanoseconds(0));
    if (!r) return trip(FaultKind::bus_error, "", r.error().describe());
    if (!r->has_value()) return {};
    const CanFrame& frame = **r;
    ++counters_.frames_read;
    auto m = cs::decode(frame, config_.firmware);
    if (!m) {
      if (!frame.extended && axes_.hub_of(cs::node_of(frame.id))) ++counters_.decode_errors;
      continue;
    }
    axes_.apply(*m, clock_.now());
  }
  return {};
}

Status HardwareBackend::send_to_all(const cs::Body& body) {
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    const cs::Message m{node_ids_[hub], body};
    if (auto s = bus_.send(cs::encode(m, config_.firmware)); !s) {
      return Error{"cannot send to " + axes_.axes()[hub].label + ": " + s.error().describe(),
                   "hardware.bus"};
    }
  }
  return {};
}

Status HardwareBackend::fail_activation(Error error) {
  send_idle_all(nullptr);
  if (phase_ != Phase::unconfigured) phase_ = Phase::configured;
  return error;
}

template <typename Done>
bool HardwareBackend::wait_for(Nanoseconds deadline, Done&& done, Status& status) {
  return wait_for(deadline, done, status, [] {});
}

template <typename Done, typename Feed>
bool HardwareBackend::wait_for(Nanoseconds deadline, Done&& done, Status& status, Feed&& feed) {
  const Nanoseconds poll = seconds_to_ns(config_.poll_interval_s);
  for (;;) {
    feed();
    if (auto s = drain(); !s) {
      status = s;
      return false;
    }
    if (fault_flag_.load()) {
      status = fault_status();
      return false;
    }
    if (done()) return true;
    const Nanoseconds now = clock_.now();
    if (now >= deadline) return false;
    clock_.sleep_until(std::min(now + poll, deadline));
  }
}

// How often activate() re-sends the hold targets while it waits for closed loop: well inside
// the 100 ms bound on the gap between frames to an armed axis (and a 0.2 s watchdog).
constexpr double kActivationFeedPeriodS = 0.02;

Status HardwareBackend::activate() {
  if (fault_flag_.load()) {
    return Error{
        "refusing to activate after a fault (" + fault_reason() + "); clear the fault first",
        "hardware"};
  }
  if (phase_ == Phase::unconfigured) {
    if (auto s = configure(); !s) return s;
  }
  if (phase_ == Phase::active) return {};
  if (auto e = bus_.error()) return Error{"bus failed: " + e->describe(), "hardware.bus"};

  auto& axes = axes_.axes();
  const double timeout_s = config_.activate_timeout_s;
  const std::string timeout_text = seconds_text(timeout_s);
  Status status;

  // 1. Every axis must be on the bus: a heartbeat and a position estimate.
  axes_.reset_observations();
  if (config_.request_estimates) {
    if (auto s = send_to_all(cs::Request{cs::cmd::get_encoder_estimates}); !s) {
      return fail_activation(s.error());
    }
  }
  const auto heard = [&] {
    return std::all_of(axes.begin(), axes.end(),
                       [](const AxisStatus& a) { return a.has_heartbeat && a.has_estimate; });
  };
  if (!wait_for(clock_.now() + seconds_to_ns(timeout_s), heard, status)) {
    if (!status) return fail_activation(status.error());
    for (const auto& a : axes) {
      if (!a.has_heartbeat) {
        return fail_activation(Error{a.label + ": no heartbeat within " + timeout_text +
                                         " (is the board powered, on this bus, at this bit "
                                         "rate, with this node id?)",
                                     "hardware.activate"});
      }
      if (!a.has_estimate) {
        return fail_activation(Error{a.label + ": no encoder estimate within " + timeout_text +
                                         " (enable encoder_rate_ms or request_estimates)",
                                     "hardware.activate"});
      }
    }
  }

  // 2. Errors from before we came are cleared; 3. calibration if asked for.
  if (auto s = send_to_all(cs::ClearErrors{}); !s) return fail_activation(s.error());
  if (config_.calibrate) {
    if (auto s = send_to_all(cs::SetAxisState{cs::axis_state::full_calibration_sequence}); !s) {
      return fail_activation(s.error());
    }
    const Nanoseconds asked = clock_.now();
    std::array<bool, kHubCount> started{};
    const auto calibrated = [&] {
      bool all = true;
      for (std::size_t i = 0; i < kHubCount; ++i) {
        const auto& a = axes[i];
        if (a.heartbeat_at <= asked) {
          all = false;
          continue;
        }
        if (a.heartbeat.axis_state != cs::axis_state::idle) started[i] = true;
        if (!(started[i] && a.heartbeat.axis_state == cs::axis_state::idle)) all = false;
      }
      return all;
    };
    if (!wait_for(asked + seconds_to_ns(config_.calibrate_timeout_s), calibrated, status)) {
      if (!status) return fail_activation(status.error());
      for (std::size_t i = 0; i < kHubCount; ++i) {
        const auto& a = axes[i];
        if (!(started[i] && a.heartbeat.axis_state == cs::axis_state::idle)) {
          return fail_activation(Error{a.label + ": calibration did not finish within " +
                                           seconds_text(config_.calibrate_timeout_s) + " (last: " +
                                           cs::axis_state_name(a.heartbeat.axis_state) +
                                           ", error " + hex8(a.heartbeat.axis_error) + ")",
                                       "hardware.activate"});
        }
      }
    }
    for (const auto& a : axes) {
      if (a.heartbeat.axis_error != 0) {
        return fail_activation(
            Error{a.label + ": calibration failed, error " + hex8(a.heartbeat.axis_error),
                  "hardware.activate"});
      }
    }
  }

  // 4. Position control with the input filter, limits, and the present position as target.
  if (auto s = send_to_all(cs::SetControllerMode{config_.control_mode, config_.input_mode}); !s) {
    return fail_activation(s.error());
  }
  if (auto s = send_to_all(cs::SetLimits{static_cast<float>(config_.vel_limit_rev_s),
                                         static_cast<float>(config_.current_limit_a)});
      !s) {
    return fail_activation(s.error());
  }
  std::array<CanFrame, kHubCount> hold{};  // the present positions, as targets
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    hold[hub] =
        cs::encode({node_ids_[hub], cs::SetInputPos::make(axes[hub].estimate.pos_rev, 0, 0)},
                   config_.firmware);
  }
  if (auto s = bus_.send_many(hold); !s) return fail_activation(s.error());

  // 5. Closed loop, confirmed by a heartbeat of every axis sent after the request. While
  // waiting, the hold targets go out every tick so that no armed axis goes without a frame
  // (its watchdog); the first axis that refuses (an error in a heartbeat after the request)
  // idles them all at once instead of waiting out the timeout.
  if (auto s = send_to_all(cs::SetAxisState{cs::axis_state::closed_loop_control}); !s) {
    return fail_activation(s.error());
  }
  const Nanoseconds asked = clock_.now();
  const Nanoseconds feed_period = seconds_to_ns(kActivationFeedPeriodS);
  Nanoseconds fed = asked;
  const auto refused = [&](const AxisStatus& a) {
    return a.heartbeat_at > asked && a.heartbeat.axis_error != 0;
  };
  const auto closed = [&] {
    if (std::any_of(axes.begin(), axes.end(), refused)) return true;  // stop waiting
    return std::all_of(axes.begin(), axes.end(), [&](const AxisStatus& a) {
      return a.heartbeat_at > asked &&
             a.heartbeat.axis_state == cs::axis_state::closed_loop_control &&
             a.heartbeat.axis_error == 0;
    });
  };
  const auto feed = [&] {
    if (clock_.now() - fed < feed_period) return;
    fed = clock_.now();
    (void)bus_.send_many(hold);  // a failed send shows as a bus error in drain()
  };
  const bool waited = wait_for(asked + seconds_to_ns(timeout_s), closed, status, feed);
  for (const auto& a : axes) {
    if (!refused(a)) continue;
    return fail_activation(Error{a.label + ": refused CLOSED_LOOP_CONTROL (state " +
                                     cs::axis_state_name(a.heartbeat.axis_state) + ", error " +
                                     hex8(a.heartbeat.axis_error) + "); every axis commanded IDLE",
                                 "hardware.activate"});
  }
  if (!waited) {
    if (!status) return fail_activation(status.error());
    for (const auto& a : axes) {
      const bool ok = a.heartbeat_at > asked &&
                      a.heartbeat.axis_state == cs::axis_state::closed_loop_control &&
                      a.heartbeat.axis_error == 0;
      if (!ok) {
        return fail_activation(Error{a.label + ": no heartbeat in CLOSED_LOOP_CONTROL within " +
                                         timeout_text +
                                         " (last: " + cs::axis_state_name(a.heartbeat.axis_state) +
                                         ", error " + hex8(a.heartbeat.axis_error) + ")",
                                     "hardware.activate"});
      }
    }
  }

  phase_ = Phase::active;
  t0_ = clock_.now();
  active_at_ = t0_;
  deadline_ = t0_;
  return {};
}

// ---- the tick ----------------------------------------------------------------------------

Status HardwareBackend::check_safety(Nanoseconds now) {
  if (fault_flag_.load()) {
    std::lock_guard lock(fault_mutex_);
    if (fault_ && fault_->t_s < 0.0) fault_->t_s = ns_to_seconds(now - t0_);
    if (phase_ == Phase::active) phase_ = Phase::stopped;
    return fault_ ? Status(Error{fault_->describe(), "hardware"}) : Status();
  }
  if (auto e = bus_.error()) return trip(FaultKind::bus_error, "", e->describe());
  if (phase_ != Phase::active) return {};

  const Nanoseconds hb_limit = seconds_to_ns(config_.heartbeat_timeout_s);
  const Nanoseconds est_limit = seconds_to_ns(config_.estimate_timeout_s);
  for (const auto& a : axes_.axes()) {
    const Nanoseconds hb_age = now - a.heartbeat_at;
    if (hb_age > hb_limit) {
      return trip(FaultKind::heartbeat_lost, a.label,
                  "no heartbeat for " + seconds_text(ns_to_seconds(hb_age), 2) + " (limit " +
                      seconds_text(ns_to_seconds(hb_limit), 2) + ")");
    }
    if (a.heartbeat.axis_error != 0) {
      return trip(FaultKind::axis_error, a.label,
                  "error " + hex8(a.heartbeat.axis_error) + " in heartbeat (state " +
                      cs::axis_state_name(a.heartbeat.axis_state) + ")");
    }
    if (a.heartbeat_at > active_at_ &&
        a.heartbeat.axis_state != cs::axis_state::closed_loop_control) {
      return trip(
          FaultKind::axis_error, a.label,
          "left CLOSED_LOOP_CONTROL (now " + cs::axis_state_name(a.heartbeat.axis_state) + ")");
    }
    if (config_.estimate_timeout_s > 0.0 && now - a.estimate_at > est_limit) {
      return trip(FaultKind::estimate_lost, a.label,
                  "no encoder estimate for " + seconds_text(ns_to_seconds(now - a.estimate_at), 2) +
                      " (limit " + seconds_text(config_.estimate_timeout_s, 2) + ")");
    }
  }
  return {};
}

Status HardwareBackend::read(RobotState& state) {
  if (phase_ == Phase::unconfigured) return Error{"not configured", "hardware"};
  if (auto s = drain(); !s) return s;
  const Nanoseconds now = clock_.now();
  if (auto s = check_safety(now); !s) return s;
  fill_state(now, state);
  return {};
}

Status HardwareBackend::observe(RobotState& state) {
  if (phase_ == Phase::unconfigured) return Error{"not configured", "hardware"};
  if (config_.request_estimates) {
    if (auto s = send_to_all(cs::Request{cs::cmd::get_encoder_estimates}); !s) return s;
  }
  if (auto s = drain(); !s) return s;  // only a bus failure
  fill_state(clock_.now(), state);
  return {};
}

void HardwareBackend::fill_state(Nanoseconds now, RobotState& state) const {
  std::array<double, kHubCount> pos_rev{};
  std::array<double, kHubCount> vel_rev_s{};
  const auto& axes = axes_.axes();
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    pos_rev[hub] = static_cast<double>(axes[hub].estimate.pos_rev) - config_.motor_zero_rev[hub];
    vel_rev_s[hub] = static_cast<double>(axes[hub].estimate.vel_rev_s);
  }
  const auto pos_rad = kin::hubs_from_motor_turns(robot_, pos_rev);
  const auto vel_rad_s = kin::hubs_from_motor_turns(robot_, vel_rev_s);
  state.t_s = ns_to_seconds(now - t0_);
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    state.hubs[hub].pos_rad = pos_rad[hub];
    state.hubs[hub].vel_rad_s = vel_rad_s[hub];
  }
  state.has_body_pose = false;
}

Status HardwareBackend::write(const HubTargets& targets) {
  if (auto s = fault_status(); !s) return s;
  if (phase_ != Phase::active) return Error{"not active (activate() first)", "hardware"};
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    if (!std::isfinite(targets.pos_rad[hub]) || !std::isfinite(targets.vel_rad_s[hub])) {
      return trip(FaultKind::bad_target, axes_.axes()[hub].label,
                  "non-finite target for hub " + std::to_string(hub));
    }
  }
  const auto pos_rev = kin::motor_turns_from_hubs(robot_, targets.pos_rad);
  const auto vel_rev_s = kin::motor_turns_from_hubs(robot_, targets.vel_rad_s);
  constexpr double kVelFfMax = 32.767;
  std::array<CanFrame, 2 * kHubCount> frames{};
  std::size_t n = 0;
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    if (std::abs(vel_rev_s[hub]) > kVelFfMax) ++counters_.vel_ff_saturated;
    const cs::Message m{
        node_ids_[hub],
        cs::SetInputPos::make(pos_rev[hub] + config_.motor_zero_rev[hub], vel_rev_s[hub], 0.0)};
    frames[n++] = cs::encode(m, config_.firmware);
  }
  if (config_.request_estimates) {
    for (std::size_t hub = 0; hub < kHubCount; ++hub) {
      const cs::Message m{node_ids_[hub], cs::Request{cs::cmd::get_encoder_estimates}};
      frames[n++] = cs::encode(m, config_.firmware);
    }
  }
  if (auto s = bus_.send_many(std::span<const CanFrame>(frames.data(), n)); !s) {
    return trip(FaultKind::bus_error, "", "cannot send the targets: " + s.error().describe());
  }
  ++counters_.ticks;
  return {};
}

Status HardwareBackend::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return Error{"dt must be > 0", "dt_s"};
  const Nanoseconds dt = seconds_to_ns(dt_s);
  const Nanoseconds now = clock_.now();
  if (phase_ != Phase::active) {
    clock_.sleep_until(now + dt);
    return fault_status();
  }
  deadline_ += dt;
  if (deadline_ + dt < now) {
    // More than a whole period late (a stalled process): skip the missed ticks rather
    // than firing them back to back.
    ++counters_.overruns;
    deadline_ = now;
  }
  clock_.sleep_until(deadline_);
  return fault_status();
}

void HardwareBackend::stop() noexcept {
  send_idle_all(nullptr);
  if (phase_ == Phase::active) phase_ = Phase::stopped;
}

}  // namespace wheg::hardware
