#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include <wheg/hardware/odrive_emulator.hpp>

namespace wheg::hardware {
namespace {

namespace cs = cansimple;

double clamp_abs(double x, double limit) {
  return std::clamp(x, -limit, limit);
}

}  // namespace

OdriveEmulator::OdriveEmulator(EmulatorConfig config, Nanoseconds start)
    : config_(std::move(config)), sim_t_(start) {
  axes_.reserve(config_.node_ids.size());
  const Nanoseconds hb = seconds_to_ns(config_.heartbeat_period_s);
  const Nanoseconds enc = seconds_to_ns(config_.encoder_period_s);
  for (std::size_t i = 0; i < config_.node_ids.size(); ++i) {
    EmulatedAxis a;
    a.node_id = config_.node_ids[i];
    a.calibrated = config_.calibrated;
    a.vel_limit_rev_s = config_.vel_limit_rev_s;
    a.current_limit_a = config_.current_limit_a;
    a.state_since = start;
    a.last_feed = start;
    // Boards are not synchronised: spread the first messages over the period, fixed offsets.
    const auto n = static_cast<Nanoseconds::rep>(config_.node_ids.size());
    const auto k = static_cast<Nanoseconds::rep>(i);
    a.next_heartbeat = start + hb * k / n;
    a.next_estimate = start + enc * k / n;
    axes_.push_back(a);
  }
  log_.reserve(std::min<std::size_t>(config_.log_capacity, 4096));
}

EmulatedAxis* OdriveEmulator::find(std::uint8_t node_id) {
  for (auto& a : axes_) {
    if (a.node_id == node_id) return &a;
  }
  return nullptr;
}

const EmulatedAxis* OdriveEmulator::axis(std::uint8_t node_id) const {
  for (const auto& a : axes_) {
    if (a.node_id == node_id) return &a;
  }
  return nullptr;
}

bool OdriveEmulator::all_in_state(std::uint8_t state) const {
  return std::all_of(axes_.begin(), axes_.end(),
                     [&](const EmulatedAxis& a) { return a.state == state; });
}

std::optional<Nanoseconds> OdriveEmulator::all_idle_since() const {
  if (!all_in_state(cs::axis_state::idle)) return std::nullopt;
  Nanoseconds latest{0};
  for (const auto& a : axes_) latest = std::max(latest, a.state_since);
  return latest;
}

std::size_t OdriveEmulator::board_partner(std::size_t index) const {
  const std::size_t partner = index ^ 1u;
  return partner < axes_.size() ? partner : index;
}

void OdriveEmulator::set_state(EmulatedAxis& a, std::uint8_t state, Nanoseconds now) {
  if (a.state == state) return;
  a.state = state;
  a.state_since = now;
  if (state == cs::axis_state::closed_loop_control) {
    // As the firmware does: hold where it is, so entering closed loop never jumps.
    a.input_pos_rev = a.pos_rev;
    a.setpoint_pos_rev = a.pos_rev;
    a.input_vel_rev_s = 0.0;
    a.setpoint_vel_rev_s = 0.0;
    a.input_torque_nm = 0.0;
    a.setpoint_torque_nm = 0.0;
    a.last_feed = now;
  }
}

void OdriveEmulator::disarm(EmulatedAxis& a, std::uint32_t error, Nanoseconds now) {
  a.error |= error;
  set_state(a, cs::axis_state::idle, now);
}

void OdriveEmulator::set_plant(AxisPlant* plant) {
  plant_ = plant;
  if (plant_ != nullptr) plant_->attach(axes_);
}

void OdriveEmulator::drop_heartbeats(std::uint8_t node_id, bool drop) {
  if (auto* a = find(node_id)) a->drop_heartbeats = drop;
}

void OdriveEmulator::drop_next_heartbeats(std::uint8_t node_id, std::uint32_t count) {
  if (auto* a = find(node_id)) a->heartbeats_to_drop = count;
}

void OdriveEmulator::set_calibrated(std::uint8_t node_id, bool calibrated) {
  if (auto* a = find(node_id)) a->calibrated = calibrated;
}

void OdriveEmulator::drop_estimates(std::uint8_t node_id, bool drop) {
  if (auto* a = find(node_id)) a->drop_estimates = drop;
}

void OdriveEmulator::raise_error(std::uint8_t node_id, std::uint32_t code, Nanoseconds now) {
  if (auto* a = find(node_id)) disarm(*a, code, now);
}

void OdriveEmulator::send(CanBus& out, const cs::Message& m) {
  if (silent_) return;
  if (out.send(cs::encode(m, config_.firmware))) ++frames_sent_;
}

void OdriveEmulator::send_heartbeat(EmulatedAxis& a, Nanoseconds now, CanBus& out) {
  if (a.drop_heartbeats || silent_) return;
  if (a.heartbeats_to_drop > 0) {
    --a.heartbeats_to_drop;
    return;
  }
  cs::Heartbeat h;
  h.axis_error = a.error;
  h.axis_state = a.state;
  h.trajectory_done = true;
  if (config_.firmware == cs::Firmware::v0_5) {
    h.motor_flags = (a.error & cs::axis_error_0_5::motor_failed) != 0 ? 1 : 0;
  }
  send(out, {a.node_id, h});
  a.last_heartbeat_sent = now;
  ++a.heartbeats_sent;
  if (a.error != 0 && !a.first_error_heartbeat) a.first_error_heartbeat = now;
}

void OdriveEmulator::send_estimate(EmulatedAxis& a, CanBus& out) {
  if (a.drop_estimates || silent_) return;
  send(out, {a.node_id,
             cs::EncoderEstimates{static_cast<float>(a.pos_rev), static_cast<float>(a.vel_rev_s)}});
  ++a.estimates_sent;
}

void OdriveEmulator::reply(EmulatedAxis& a, std::uint8_t cmd_id, Nanoseconds now, CanBus& out) {
  switch (cmd_id) {
    case cs::cmd::heartbeat:
      send_heartbeat(a, now, out);
      return;
    case cs::cmd::get_error:
      if (config_.firmware == cs::Firmware::v0_5) {
        send(out, {a.node_id, cs::MotorError{(a.error & cs::axis_error_0_5::motor_failed) != 0
                                                 ? std::uint64_t{0x8}
                                                 : std::uint64_t{0}}});
      } else {
        send(out, {a.node_id, cs::ErrorStatus{a.error, a.error}});
      }
      return;
    case cs::cmd::get_encoder_estimates:
      send_estimate(a, out);
      return;
    case cs::cmd::get_iq:
      send(out, {a.node_id, cs::Iq{static_cast<float>(a.iq_a), static_cast<float>(a.iq_a)}});
      return;
    case cs::cmd::get_bus_voltage_current:
      send(out, {a.node_id, cs::BusVoltageCurrent{static_cast<float>(config_.bus_voltage_v),
                                                  static_cast<float>(board_current_a(a))}});
      return;
    case cs::cmd::get_encoder_count:
      send(out, {a.node_id, encoder_count(a)});
      return;
    default:
      if (config_.firmware == cs::Firmware::v0_5) reply_0_5(a, cmd_id, out);
      return;
  }
}

cs::EncoderCount OdriveEmulator::encoder_count(const EmulatedAxis& a) const {
  const double counts = std::round(a.pos_rev * config_.encoder_cpr);
  // The shadow count is an int32 on the board: it wraps, as the firmware's does.
  const auto shadow = static_cast<std::int32_t>(
      static_cast<std::uint32_t>(static_cast<std::int64_t>(counts) & 0xFFFFFFFF));
  const std::int32_t cpr = std::max<std::int32_t>(config_.encoder_cpr, 1);
  return {shadow, ((shadow % cpr) + cpr) % cpr};
}

double OdriveEmulator::board_current_a(const EmulatedAxis& a) const {
  // Mechanical power of the board's two motors over the bus voltage, plus the board's own.
  const std::size_t index = static_cast<std::size_t>(&a - axes_.data());
  auto power_w = [](const EmulatedAxis& b) {
    return std::abs(b.torque_nm * b.vel_rev_s * 2.0 * std::numbers::pi);
  };
  const std::size_t partner = board_partner(index);
  const double total_w = power_w(a) + (partner != index ? power_w(axes_[partner]) : 0.0);
  return config_.idle_bus_current_a + total_w / std::max(config_.bus_voltage_v, 1.0);
}

// The reads whose ids 0.6 gave to other messages.
void OdriveEmulator::reply_0_5(EmulatedAxis& a, std::uint8_t cmd_id, CanBus& out) {
  switch (cmd_id) {
    case cs::cmd::get_encoder_error:
      send(out, {a.node_id, cs::EncoderError{0}});  // the encoder model never fails
      return;
    case cs::cmd::get_sensorless_error:
      send(out, {a.node_id, cs::SensorlessError{0}});
      return;
    case cs::cmd::get_sensorless_estimates:
      // No sensorless estimator runs with an encoder; report what the encoder sees.
      send(out, {a.node_id, cs::SensorlessEstimates{static_cast<float>(a.pos_rev),
                                                    static_cast<float>(a.vel_rev_s)}});
      return;
    case cs::cmd::get_controller_error:
      send(out, {a.node_id, cs::ControllerError{0}});  // no overspeed or spin-out model
      return;
    default:
      return;  // reads this emulator does not model stay unanswered, as unknown ones do
  }
}

void OdriveEmulator::handle(const CanFrame& frame, Nanoseconds now, CanBus& out) {
  auto decoded = cs::decode(frame, config_.firmware);
  if (!decoded) {
    ++decode_errors_;
    return;
  }
  const cs::Message& m = *decoded;
  EmulatedAxis* axis_ptr = find(m.node_id);
  if (axis_ptr == nullptr) return;  // another node's frame
  EmulatedAxis& a = *axis_ptr;
  const std::size_t index = static_cast<std::size_t>(axis_ptr - axes_.data());
  a.last_feed = now;  // every frame to the axis feeds its watchdog, as in the firmware

  // Only host -> axis traffic is a command; our own kind of messages from another emulator
  // (heartbeats, estimates) are not.
  const bool command = !cs::is_axis_message(m.body);
  if (!command) return;
  ++commands_;
  if (log_.size() < config_.log_capacity) log_.push_back({now, m});

  if (const auto* r = std::get_if<cs::Request>(&m.body)) {
    reply(a, r->cmd_id, now, out);
  } else if (std::holds_alternative<cs::Estop>(m.body)) {
    disarm(a, cs::axis_error_0_5::estop_requested, now);
  } else if (const auto* s = std::get_if<cs::SetAxisState>(&m.body)) {
    switch (s->requested_state) {
      case cs::axis_state::idle:
        set_state(a, cs::axis_state::idle, now);
        break;
      case cs::axis_state::closed_loop_control:
        if (a.error != 0) break;  // a pending error keeps the axis disarmed
        if (!a.calibrated) {
          disarm(a, cs::axis_error_0_5::invalid_state, now);
          break;
        }
        set_state(a, cs::axis_state::closed_loop_control, now);
        break;
      case cs::axis_state::full_calibration_sequence:
      case cs::axis_state::motor_calibration:
      case cs::axis_state::encoder_offset_calibration:
        if (a.error != 0) break;
        set_state(a, static_cast<std::uint8_t>(s->requested_state), now);
        a.calibration_end = now + seconds_to_ns(config_.calibration_time_s);
        break;
      default:
        disarm(a, cs::axis_error_0_5::invalid_state, now);
        break;
    }
  } else if (const auto* cm = std::get_if<cs::SetControllerMode>(&m.body)) {
    if (cm->control_mode == cs::control_mode::position &&
        a.control_mode != cs::control_mode::position) {
      // As the firmware's control_mode_updated(): position control starts where it is.
      a.input_pos_rev = a.pos_rev;
      a.setpoint_pos_rev = a.pos_rev;
    }
    a.control_mode = cm->control_mode;
    a.input_mode = cm->input_mode;
  } else if (std::holds_alternative<cs::SetInputPos>(m.body) ||
             std::holds_alternative<cs::SetInputVel>(m.body) ||
             std::holds_alternative<cs::SetInputTorque>(m.body) ||
             std::holds_alternative<cs::SetLimits>(m.body)) {
    apply_input(a, m.body);
  } else if (std::holds_alternative<cs::ClearErrors>(m.body)) {
    // 0.5.x clears the whole board (odrv.clear_errors()).
    a.error = 0;
    axes_[board_partner(index)].error = 0;
    a.first_error_heartbeat.reset();
    axes_[board_partner(index)].first_error_heartbeat.reset();
  } else if (std::holds_alternative<cs::Reboot>(m.body)) {
    for (std::size_t k : {index, board_partner(index)}) {
      EmulatedAxis& b = axes_[k];
      set_state(b, cs::axis_state::idle, now);
      b.error = 0;
      b.pos_rev = 0.0;  // incremental encoders forget where they were
      b.vel_rev_s = 0.0;
      b.calibrated = config_.calibrated;
      b.first_error_heartbeat.reset();
    }
  }
}

void OdriveEmulator::apply_input(EmulatedAxis& a, const cs::Body& body) {
  auto finite = [&](std::initializer_list<double> xs) {
    const bool ok = std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
    if (!ok) ++a.non_finite_inputs;  // dropped whole: a NaN never reaches the controller
    return ok;
  };
  if (const auto* p = std::get_if<cs::SetInputPos>(&body)) {
    if (!finite({p->pos_rev})) return;
    a.input_pos_rev = p->pos_rev;
    a.input_vel_rev_s = p->vel_ff_rev_s();
    a.input_torque_nm = p->torque_ff_nm();
  } else if (const auto* v = std::get_if<cs::SetInputVel>(&body)) {
    if (!finite({v->vel_rev_s, v->torque_ff_nm})) return;
    a.input_vel_rev_s = v->vel_rev_s;
    a.input_torque_nm = v->torque_ff_nm;
  } else if (const auto* t = std::get_if<cs::SetInputTorque>(&body)) {
    if (!finite({t->torque_nm})) return;
    a.input_torque_nm = t->torque_nm;
  } else if (const auto* l = std::get_if<cs::SetLimits>(&body)) {
    if (!finite({l->vel_limit_rev_s, l->current_limit_a})) return;
    a.vel_limit_rev_s = std::abs(l->vel_limit_rev_s);
    a.current_limit_a = std::abs(l->current_limit_a);
  }
}

std::uint64_t OdriveEmulator::non_finite_inputs() const {
  std::uint64_t n = 0;
  for (const auto& a : axes_) n += a.non_finite_inputs;
  return n;
}

// ODrive's trap_traj: a trapezoid to the input position within the trajectory's velocity,
// acceleration and deceleration limits, computed online (brake when the remaining distance
// needs it, else accelerate toward the cruise velocity).
void OdriveEmulator::trap_traj_input(EmulatedAxis& a, double dt) const {
  const double err = a.input_pos_rev - a.setpoint_pos_rev;
  const double decel = std::max(config_.trap_decel_limit_rev_s2, 1e-9);
  const double accel = std::max(config_.trap_accel_limit_rev_s2, 1e-9);
  const double stop_vel = std::copysign(std::sqrt(2.0 * decel * std::abs(err)), err);
  const double wanted = clamp_abs(stop_vel, config_.trap_vel_limit_rev_s);
  const double rate = std::abs(wanted) < std::abs(a.setpoint_vel_rev_s) ? decel : accel;
  const double dv = std::clamp(wanted - a.setpoint_vel_rev_s, -rate * dt, rate * dt);
  a.setpoint_vel_rev_s += dv;
  a.setpoint_pos_rev += a.setpoint_vel_rev_s * dt;
  if (std::abs(err) < 1e-6 && std::abs(a.setpoint_vel_rev_s) < rate * dt) {
    a.setpoint_pos_rev = a.input_pos_rev;
    a.setpoint_vel_rev_s = 0.0;
  }
}

void OdriveEmulator::position_input(EmulatedAxis& a, double dt) const {
  if (a.input_mode == cs::input_mode::pos_filter) {
    // Critically damped second-order filter of the input, driven by the feed-forward
    // too, so a ramp with the right vel_ff is followed without lag.
    const double w = config_.input_filter_bandwidth_rad_s;
    const double accel = w * w * (a.input_pos_rev - a.setpoint_pos_rev) +
                         2.0 * w * (a.input_vel_rev_s - a.setpoint_vel_rev_s);
    a.setpoint_vel_rev_s += accel * dt;
    a.setpoint_pos_rev += a.setpoint_vel_rev_s * dt;
  } else if (a.input_mode == cs::input_mode::trap_traj) {
    trap_traj_input(a, dt);
  } else {
    a.setpoint_pos_rev = a.input_pos_rev;
    a.setpoint_vel_rev_s = a.input_vel_rev_s;
  }
}

// The firmware's input stage: from the last inputs to the controller's setpoints.
void OdriveEmulator::input_stage(EmulatedAxis& a, double dt) const {
  a.setpoint_torque_nm = a.input_torque_nm;
  if (a.control_mode == cs::control_mode::position) {
    position_input(a, dt);
  } else if (a.control_mode == cs::control_mode::velocity) {
    if (a.input_mode == cs::input_mode::vel_ramp) {
      const double step = config_.vel_ramp_rate_rev_s2 * dt;
      a.setpoint_vel_rev_s += std::clamp(a.input_vel_rev_s - a.setpoint_vel_rev_s, -step, step);
    } else {
      a.setpoint_vel_rev_s = a.input_vel_rev_s;
    }
    a.setpoint_pos_rev = a.pos_rev;  // position mode, when it comes back, starts here
  } else {
    a.setpoint_vel_rev_s = a.vel_rev_s;
    a.setpoint_pos_rev = a.pos_rev;
  }
}

// The motor with no load: tracks the position setpoint with a first-order lag, the velocity
// setpoint at once; in torque mode the rotor's inertia takes the torque.
double OdriveEmulator::unloaded_motor_vel_rev_s(const EmulatedAxis& a, double dt) const {
  if (a.control_mode == cs::control_mode::position) {
    return a.setpoint_vel_rev_s + (a.setpoint_pos_rev - a.pos_rev) / config_.motor_time_constant_s;
  }
  if (a.control_mode == cs::control_mode::velocity) return a.setpoint_vel_rev_s;
  const double inertia = std::max(config_.rotor_inertia_kg_m2, 1e-9);
  return a.vel_rev_s + a.setpoint_torque_nm / inertia / (2.0 * std::numbers::pi) * dt;
}

void OdriveEmulator::integrate(EmulatedAxis& a, double dt) {
  const double prev_vel = a.vel_rev_s;
  const bool armed = a.state == cs::axis_state::closed_loop_control;
  if (armed) {
    input_stage(a, dt);
    a.vel_rev_s = clamp_abs(unloaded_motor_vel_rev_s(a, dt), a.vel_limit_rev_s);
  } else {
    a.vel_rev_s *= std::exp(-dt / 0.05);  // disarmed: coasting to a stop
  }
  a.pos_rev += a.vel_rev_s * dt;
  const double accel_rad_s2 = (a.vel_rev_s - prev_vel) / dt * 2.0 * std::numbers::pi;
  const double torque_nm = a.control_mode == cs::control_mode::torque
                               ? a.setpoint_torque_nm
                               : config_.rotor_inertia_kg_m2 * accel_rad_s2 + a.input_torque_nm;
  const double limit_nm = a.current_limit_a * config_.torque_constant_nm_a;
  a.torque_nm = armed ? clamp_abs(torque_nm, limit_nm) : 0.0;
}

// An encoder never reads NaN: should the model or the plant produce one, the axis stays
// where it was, at rest.
void OdriveEmulator::keep_estimates_finite() {
  for (std::size_t i = 0; i < axes_.size() && i < previous_.size(); ++i) {
    EmulatedAxis& a = axes_[i];
    if (std::isfinite(a.pos_rev) && std::isfinite(a.vel_rev_s)) continue;
    a.pos_rev = previous_[i].first;
    a.vel_rev_s = 0.0;
    a.setpoint_pos_rev = std::isfinite(a.setpoint_pos_rev) ? a.setpoint_pos_rev : a.pos_rev;
    a.setpoint_vel_rev_s = std::isfinite(a.setpoint_vel_rev_s) ? a.setpoint_vel_rev_s : 0.0;
  }
}

void OdriveEmulator::advance_to(Nanoseconds now, CanBus& out) {
  const Nanoseconds step = seconds_to_ns(config_.step_s);
  const Nanoseconds hb = seconds_to_ns(config_.heartbeat_period_s);
  const Nanoseconds enc = seconds_to_ns(config_.encoder_period_s);
  // A stalled caller (a paused process) resumes from now rather than replaying the gap.
  if (now - sim_t_ > Nanoseconds(500'000'000)) sim_t_ = now - Nanoseconds(500'000'000);
  while (sim_t_ < now) {
    const Nanoseconds t = std::min(sim_t_ + step, now);
    const double dt = ns_to_seconds(t - sim_t_);
    sim_t_ = t;
    previous_.clear();
    for (const auto& a : axes_) previous_.push_back({a.pos_rev, a.vel_rev_s});
    for (auto& a : axes_) integrate(a, dt);
    if (plant_ != nullptr) plant_->step(axes_, dt);
    keep_estimates_finite();
    for (auto& a : axes_) a.iq_a = a.torque_nm / config_.torque_constant_nm_a;
    for (auto& a : axes_) {
      if ((a.state == cs::axis_state::full_calibration_sequence ||
           a.state == cs::axis_state::motor_calibration ||
           a.state == cs::axis_state::encoder_offset_calibration) &&
          t >= a.calibration_end) {
        a.calibrated = true;
        set_state(a, cs::axis_state::idle, t);
      }
      if (config_.watchdog_timeout_s > 0.0 && a.state == cs::axis_state::closed_loop_control &&
          t - a.last_feed > seconds_to_ns(config_.watchdog_timeout_s)) {
        disarm(a, cs::axis_error_0_5::watchdog_timer_expired, t);
      }
      if (t >= a.next_estimate) {
        send_estimate(a, out);
        a.next_estimate += enc;
        if (a.next_estimate <= t) a.next_estimate = t + enc;
      }
      if (t >= a.next_heartbeat) {
        send_heartbeat(a, t, out);
        a.next_heartbeat += hb;
        if (a.next_heartbeat <= t) a.next_heartbeat = t + hb;
      }
    }
  }
}

void OdriveEmulator::step(CanBus& bus, Nanoseconds now) {
  for (int i = 0; i < 4096; ++i) {
    auto r = bus.receive(Nanoseconds(0));
    if (!r || !r->has_value()) break;
    handle(**r, now, bus);
  }
  advance_to(now, bus);
}

Nanoseconds OdriveEmulator::next_due() const {
  Nanoseconds next = sim_t_ + seconds_to_ns(config_.step_s);
  for (const auto& a : axes_) next = std::min({next, a.next_estimate, a.next_heartbeat});
  return next;
}

// ---- EmulatorRunner ----------------------------------------------------------------------

EmulatorRunner::EmulatorRunner(OdriveEmulator& emulator, CanBus& bus, Clock& clock)
    : emulator_(emulator), bus_(bus), clock_(clock), thread_([this] { run(); }) {}

EmulatorRunner::~EmulatorRunner() {
  stop();
}

void EmulatorRunner::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void EmulatorRunner::run() {
  bool bus_down = false;
  while (!stop_.load()) {
    if (close_requested_.exchange(false)) {
      std::lock_guard lock(mutex_);
      bus_.close();
      bus_down = true;
    }
    std::optional<CanFrame> frame;
    if (!bus_down) {
      Nanoseconds wait;
      {
        std::lock_guard lock(mutex_);
        wait = emulator_.next_due() - clock_.now();
      }
      wait = std::clamp(wait, Nanoseconds(0), Nanoseconds(1'000'000));
      auto r = bus_.receive(wait);
      if (!r) {
        bus_down = true;  // the motors keep running (and the watchdog keeps watching)
      } else {
        frame = *r;
      }
    } else {
      clock_.sleep_until(clock_.now() + Nanoseconds(1'000'000));
    }
    std::lock_guard lock(mutex_);
    const Nanoseconds now = clock_.now();
    if (frame) emulator_.handle(*frame, now, bus_);
    if (!bus_down) {
      for (int i = 0; i < 256; ++i) {
        auto more = bus_.receive(Nanoseconds(0));
        if (!more || !more->has_value()) break;
        emulator_.handle(**more, now, bus_);
      }
    }
    emulator_.advance_to(now, bus_);
  }
}

}  // namespace wheg::hardware
