#pragma once
// Four ODrive boards (eight axes) as seen from the CAN bus, for tests and for running the
// hardware path with no hardware: per-axis state machine (IDLE, calibration, closed loop),
// cyclic heartbeats and encoder estimates, RTR reads, errors, the CAN watchdog, and a
// firmware's input stage for every control mode (position, velocity, torque) and input mode
// the codec knows (passthrough, vel_ramp, pos_filter, trap_traj), and an unloaded motor that
// follows the setpoints (first order in position and velocity mode, the rotor's inertia in
// torque mode) within the velocity limit.
// Fault injection: drop an axis's heartbeats or estimates, raise an axis error, go silent.
//
// The emulator is driven by time passed in (no clock of its own): step(bus, now) takes what
// arrived and moves the motors to `now`, so a test can run it in lock-step with a ManualClock
// or in a thread with the real clock (EmulatorRunner).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>

namespace wheg::hardware {

struct EmulatorConfig {
  // Consecutive pairs are one board (axis0, axis1): Clear_Errors and Reboot act on both.
  std::vector<std::uint8_t> node_ids{0x0A, 0x0B, 0x0C, 0x0D, 0x0E, 0x0F, 0x10, 0x11};
  cansimple::Firmware firmware = cansimple::Firmware::v0_5;
  double heartbeat_period_s = 0.1;             // heartbeat_rate_ms (0.5.4 default)
  double encoder_period_s = 0.01;              // encoder_rate_ms (0.5.4 default)
  double step_s = 0.001;                       // motor model step
  double input_filter_bandwidth_rad_s = 30.0;  // pos_filter: critically damped, this bandwidth
  double motor_time_constant_s = 0.01;         // position tracking lag of the motor
  double vel_ramp_rate_rev_s2 = 1.0;           // vel_ramp input mode (firmware default)
  double trap_vel_limit_rev_s = 2.0;           // trap_traj input mode (firmware defaults)
  double trap_accel_limit_rev_s2 = 0.5;
  double trap_decel_limit_rev_s2 = 0.5;
  double vel_limit_rev_s = 40.0;  // until Set_Limits says otherwise
  double current_limit_a = 30.0;
  double torque_constant_nm_a = 0.03;  // Iq = torque / this
  std::int32_t encoder_cpr = 8192;     // counts per turn (Get_Encoder_Count)
  double idle_bus_current_a = 0.05;    // a board's own draw
  double rotor_inertia_kg_m2 = 1e-4;
  double bus_voltage_v = 24.0;
  bool calibrated = true;  // false: closed loop needs FULL_CALIBRATION_SEQUENCE first
  double calibration_time_s = 2.0;
  double watchdog_timeout_s = 0.0;     // 0: off (ODrive's default); else idle + error on expiry
  std::size_t log_capacity = 100'000;  // commands kept for inspection (the first ones)
};

// One axis as the emulator holds it (a snapshot for tests and status lines).
struct EmulatedAxis {
  std::uint8_t node_id = 0;
  std::uint8_t state = cansimple::axis_state::idle;
  std::uint32_t error = 0;
  bool calibrated = true;
  std::uint32_t control_mode = cansimple::control_mode::position;
  std::uint32_t input_mode = cansimple::input_mode::passthrough;
  double input_pos_rev = 0.0;
  double input_vel_rev_s = 0.0;
  double input_torque_nm = 0.0;
  // The controller's setpoints after the input stage (filter, ramp, trajectory): what the
  // motor model, or a plant's actuator model, is driven by in the axis's control mode.
  double setpoint_pos_rev = 0.0;
  double setpoint_vel_rev_s = 0.0;
  double setpoint_torque_nm = 0.0;
  double pos_rev = 0.0;
  double vel_rev_s = 0.0;
  double torque_nm = 0.0;  // the motor's torque setpoint (inertia * acceleration + commanded)
  double iq_a = 0.0;       // torque_nm / torque constant, within the current limit
  double vel_limit_rev_s = 0.0;
  double current_limit_a = 0.0;
  Nanoseconds state_since{0};  // when the present state began
  Nanoseconds last_feed{0};    // last frame addressed to the axis (watchdog)
  Nanoseconds calibration_end{0};
  Nanoseconds next_heartbeat{0};
  Nanoseconds next_estimate{0};
  Nanoseconds last_heartbeat_sent{-1};
  std::optional<Nanoseconds> first_error_heartbeat;  // first heartbeat that carried an error
  bool drop_heartbeats = false;
  std::uint32_t heartbeats_to_drop = 0;  // the next n heartbeats are not sent
  bool drop_estimates = false;
  std::uint64_t non_finite_inputs = 0;  // NaN/inf setpoints and limits, ignored
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t estimates_sent = 0;
};

// What the motors move, when it is more than their own rotor: without a plant the first-order
// motor model is the whole story; with one (the robot in a physics world, app/emu_world.cpp)
// the plant sees every motor step's control modes, setpoints and states and overwrites the
// measured motion (pos_rev, vel_rev_s), which the encoder estimates then report.
class AxisPlant {
 public:
  virtual ~AxisPlant() = default;
  // Once, when installed: set the axes' initial positions (where the load starts).
  virtual void attach(std::span<EmulatedAxis> axes) = 0;
  // After the motor model advanced every axis by dt_s (at most EmulatorConfig::step_s).
  virtual void step(std::span<EmulatedAxis> axes, double dt_s) = 0;
};

struct ReceivedCommand {
  Nanoseconds t{0};
  cansimple::Message message{};
};

class OdriveEmulator {
 public:
  explicit OdriveEmulator(EmulatorConfig config, Nanoseconds start = Nanoseconds(0));

  // One frame that arrived at `now`; replies (RTR reads) go out on `out`.
  void handle(const CanFrame& frame, Nanoseconds now, CanBus& out);
  // Moves the motors to `now` and sends the cyclic messages that fell due.
  void advance_to(Nanoseconds now, CanBus& out);
  // Takes everything that has arrived on `bus` (without waiting), then advance_to(now).
  void step(CanBus& bus, Nanoseconds now);
  // When the next cyclic message is due.
  Nanoseconds next_due() const;

  // Fault injection.
  void drop_heartbeats(std::uint8_t node_id, bool drop = true);
  void drop_next_heartbeats(std::uint8_t node_id, std::uint32_t count);
  void drop_estimates(std::uint8_t node_id, bool drop = true);
  // Sets error bits on an axis; like the firmware, the axis disarms (IDLE) at once.
  void raise_error(std::uint8_t node_id, std::uint32_t code, Nanoseconds now);
  // An uncalibrated axis refuses CLOSED_LOOP_CONTROL with INVALID_STATE (and goes IDLE).
  void set_calibrated(std::uint8_t node_id, bool calibrated);
  // Transmits nothing (a board whose CAN transmitter died); still obeys what it receives.
  void set_silent(bool silent) { silent_ = silent; }
  // Installs a load (null: none); the plant must outlive its use here. Calls attach().
  void set_plant(AxisPlant* plant);
  bool silent() const { return silent_; }

  const EmulatorConfig& config() const { return config_; }
  const std::vector<EmulatedAxis>& axes() const { return axes_; }
  const EmulatedAxis* axis(std::uint8_t node_id) const;
  bool all_in_state(std::uint8_t state) const;
  // The latest time at which an axis entered IDLE, if all are IDLE now.
  std::optional<Nanoseconds> all_idle_since() const;

  const std::vector<ReceivedCommand>& log() const { return log_; }
  void clear_log() { log_.clear(); }
  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t commands_received() const { return commands_; }
  std::uint64_t decode_errors() const { return decode_errors_; }
  // Set_Input_Pos/Vel/Torque and Set_Limits with a NaN or infinite value, over all axes:
  // ignored (the axis keeps its last setpoint), as firmware does.
  std::uint64_t non_finite_inputs() const;

 private:
  EmulatedAxis* find(std::uint8_t node_id);
  void set_state(EmulatedAxis& a, std::uint8_t state, Nanoseconds now);
  void disarm(EmulatedAxis& a, std::uint32_t error, Nanoseconds now);
  void integrate(EmulatedAxis& a, double dt_s);
  void input_stage(EmulatedAxis& a, double dt_s) const;
  void position_input(EmulatedAxis& a, double dt_s) const;
  void trap_traj_input(EmulatedAxis& a, double dt_s) const;
  double unloaded_motor_vel_rev_s(const EmulatedAxis& a, double dt_s) const;
  void apply_input(EmulatedAxis& a, const cansimple::Body& body);
  void keep_estimates_finite();
  void send(CanBus& out, const cansimple::Message& m);
  void send_heartbeat(EmulatedAxis& a, Nanoseconds now, CanBus& out);
  void send_estimate(EmulatedAxis& a, CanBus& out);
  void reply(EmulatedAxis& a, std::uint8_t cmd_id, Nanoseconds now, CanBus& out);
  void reply_0_5(EmulatedAxis& a, std::uint8_t cmd_id, CanBus& out);
  cansimple::EncoderCount encoder_count(const EmulatedAxis& a) const;
  double board_current_a(const EmulatedAxis& a) const;
  std::size_t board_partner(std::size_t index) const;

  EmulatorConfig config_;
  std::vector<EmulatedAxis> axes_;
  Nanoseconds sim_t_{0};
  bool silent_ = false;
  AxisPlant* plant_ = nullptr;
  std::vector<std::pair<double, double>> previous_;  // pos, vel before the motor step
  std::vector<ReceivedCommand> log_;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t commands_ = 0;
  std::uint64_t decode_errors_ = 0;
};

// Runs an emulator in its own thread against a bus with a thread-safe clock (SteadyClock):
// waits for frames, handles them, sends the cyclic messages on time.
class EmulatorRunner {
 public:
  // All three must outlive the runner. Starts the thread.
  EmulatorRunner(OdriveEmulator& emulator, CanBus& bus, Clock& clock);
  ~EmulatorRunner();
  EmulatorRunner(const EmulatorRunner&) = delete;
  EmulatorRunner& operator=(const EmulatorRunner&) = delete;

  // Runs f(emulator) under the runner's lock, in the caller's thread.
  template <typename F>
  auto with(F&& f) {
    std::lock_guard lock(mutex_);
    return f(emulator_);
  }
  // Asks the runner thread to close the bus (a lost link); the motors keep running.
  void close_bus() { close_requested_.store(true); }
  void stop();
  // The runner's thread, e.g. for make_thread_realtime().
  std::thread::native_handle_type native_handle() { return thread_.native_handle(); }

 private:
  void run();

  OdriveEmulator& emulator_;
  CanBus& bus_;
  Clock& clock_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> close_requested_{false};
  std::thread thread_;
};

}  // namespace wheg::hardware
