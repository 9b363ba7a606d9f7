#pragma once
// The real robot behind wheg::Backend: eight ODrive axes (four boards, two axes each) spoken
// to in CANSimple over a CanBus, paced by an injected clock.
//
//   activate(): wait until every axis is heard (heartbeat and encoder estimate), then for
//               every axis Clear_Errors, [calibration,] Set_Controller_Mode(position,
//               pos_filter), Set_Limits, Set_Input_Pos(where it is), Set_Axis_State
//               (CLOSED_LOOP_CONTROL), and wait for every heartbeat to confirm it.
//   write():    one Set_Input_Pos per axis, motor turns from hub targets (gearing.hpp), with
//               the rate target as velocity feed-forward.
//   read():     drains the bus; heartbeats and encoder estimates -> RobotState; safety checks.
//   advance():  sleeps until the next tick deadline of the clock.
//   stop():     Set_Axis_State(IDLE) to every axis; safe any time, idempotent.
//
// Safety: a heartbeat missing for longer than heartbeat_timeout_s, an axis error or an axis
// that left closed loop, encoder estimates that stop, a bus error, a non-finite target, and
// an emergency_stop() call each send IDLE to every axis at once and latch a fault naming
// the event. A latched fault makes read/write/advance fail and activate() refuse until
// clear_fault() is called.

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <wheg/core/backend.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/odrive_axis.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

inline constexpr double kMinHeartbeatPeriods = 1.5;
inline constexpr double kMaxHeartbeatTimeoutS = 5.0;
// The shortest heartbeat_timeout_s for a heartbeat period (a nanosecond under 1.5 periods, so
// that 0.15 s passes with 0.1 s in floating point).
constexpr double min_heartbeat_timeout_s(double heartbeat_period_s) {
  return kMinHeartbeatPeriods * heartbeat_period_s - 1e-9;
}

struct HardwareConfig {
  cansimple::Firmware firmware = cansimple::Firmware::v0_5;
  double heartbeat_period_s = 0.1;  // the boards' heartbeat_rate_ms (0.5.4 default 100 ms)
  // Fault when an axis's heartbeat is older than this (default three periods); at least one
  // period and a half (kMinHeartbeatPeriods) so that no axis trips between two heartbeats.
  double heartbeat_timeout_s = 0.3;
  double estimate_timeout_s = 0.25;  // fault when encoder estimates stop (cyclic every 10 ms)
  double activate_timeout_s = 1.0;   // for each waiting step of activate()
  double poll_interval_s = 0.001;    // how often activate() looks at the bus while waiting
  std::uint32_t control_mode = cansimple::control_mode::position;
  std::uint32_t input_mode = cansimple::input_mode::pos_filter;
  double vel_limit_rev_s = 0.0;  // motor side; 0: the description's motor.speed_max_rad_s
  double current_limit_a = 30.0;
  bool calibrate = false;  // run FULL_CALIBRATION_SEQUENCE before closed loop
  double calibrate_timeout_s = 30.0;
  bool request_estimates = false;  // send an RTR Get_Encoder_Estimates per axis each write()
  // Motor position [rev] that is hub angle zero, in hub order (the power-up pose).
  std::array<double, kHubCount> motor_zero_rev{};
};

enum class FaultKind {
  heartbeat_lost,
  estimate_lost,
  axis_error,
  bus_error,
  stop_request,  // emergency_stop(): the server's deadman, the page's e-stop, a signal
  bad_target,
};
std::string_view to_string(FaultKind kind);

struct HardwareFault {
  FaultKind kind = FaultKind::stop_request;
  std::string axis;     // "axis 0x0C (wheel 1 outer)", empty when not about one axis
  std::string message;  // what happened
  double t_s = 0.0;     // backend time when the loop saw it
  // "heartbeat_lost: axis 0x0C (wheel 1 outer): no heartbeat for 0.32 s (limit 0.30 s)"
  std::string describe() const;
};

struct HardwareCounters {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;          // advance() found the deadline more than a period past
  std::uint64_t decode_errors = 0;     // frames of our nodes that did not decode
  std::uint64_t vel_ff_saturated = 0;  // feed-forwards clipped to the wire's +-32.767 rev/s
  std::uint64_t frames_read = 0;
};

class HardwareBackend final : public Backend {
 public:
  enum class Phase { unconfigured, configured, active, stopped };

  // `bus` and `clock` must outlive the backend.
  HardwareBackend(RobotDescription robot, CanBus& bus, Clock& clock, HardwareConfig config = {});

  Status configure() override;
  Status activate() override;
  Status read(RobotState& state) override;
  Status write(const HubTargets& targets) override;
  Status advance(double dt_s) override;
  void stop() noexcept override;

  // Any thread: sends IDLE to every axis now and latches a stop_request fault with the reason.
  void emergency_stop(std::string_view reason) noexcept;

  // Loop thread, while faulted (every axis IDLE): drains the bus and reports the encoder
  // estimates the boards still send, so that telemetry follows wheels turned by hand. No
  // safety checks (a fault is latched already) and nothing that moves an axis; with
  // request_estimates it asks for new estimates. Estimates of a silent board stay as they
  // were last heard. Fails only when unconfigured or when the bus fails.
  Status observe(RobotState& state);
  // Any thread.
  bool faulted() const { return fault_flag_.load(); }
  std::optional<HardwareFault> fault() const;
  std::string fault_reason() const;  // empty when no fault
  // Loop thread: forgets the latched fault so that activate() may run again.
  void clear_fault();

  Phase phase() const { return phase_; }
  const AxisSet& axes() const { return axes_; }
  const HardwareCounters& counters() const { return counters_; }
  const HardwareConfig& config() const { return config_; }

 private:
  Status trip(FaultKind kind, std::string axis, std::string message);
  Status fault_status() const;
  Status drain();
  Status check_safety(Nanoseconds now);
  void fill_state(Nanoseconds now, RobotState& state) const;  // the axes' estimates as hubs
  void send_idle_all(std::string* first_error) noexcept;
  Status send_to_all(const cansimple::Body& body);
  Status fail_activation(Error error);
  template <typename Done>
  bool wait_for(Nanoseconds deadline, Done&& done, Status& status);
  // As wait_for, calling feed() on every poll (it keeps armed axes' watchdogs fed).
  template <typename Done, typename Feed>
  bool wait_for(Nanoseconds deadline, Done&& done, Status& status, Feed&& feed);

  RobotDescription robot_;
  CanBus& bus_;
  Clock& clock_;
  HardwareConfig config_;
  std::array<std::uint8_t, kHubCount> node_ids_{};  // fixed at construction: estop uses them
  AxisSet axes_{};
  Phase phase_ = Phase::unconfigured;
  Nanoseconds t0_{0};         // activation time: RobotState::t_s = 0
  Nanoseconds active_at_{0};  // heartbeats before this do not count against closed loop
  Nanoseconds deadline_{0};   // next tick
  HardwareCounters counters_{};

  mutable std::mutex fault_mutex_;
  std::optional<HardwareFault> fault_;
  std::atomic<bool> fault_flag_{false};
};

}  // namespace wheg::hardware
