#pragma once
// ODrive CANSimple as typed messages (facts.md section 4). Pure: a frame in, a message out,
// and back, with no bus and no clock. Identifier = node_id << 5 | cmd_id on standard 11-bit
// ids; payloads little-endian, floats IEEE-754 binary32.
//
// Firmware 0.5.x and 0.6 differ in four messages:
//   Heartbeat    0.5.x: flags @5 motor, @6 encoder, @7 controller (bit 7 trajectory done)
//                0.6:   u8 procedure_result @5, trajectory_done bit 0 of @6
//   0x003        0.5.x: Get_Motor_Error, u64 motor error @0
//                0.6:   Get_Error, u32 active_errors @0, u32 disarm_reason @4
//   Reboot       0.5.x: empty; 0.6: u8 action @0
//   Clear_Errors 0.5.x: empty; 0.6: u8 identify @0
// Length codes on encode are ODrive's (cansimple_spec.hpp): 8 for every message with a
// payload, also single-value ones (Set_Axis_State, Set_Input_Torque) and read requests
// (RTR); 0 for Estop and, on 0.5.x, Reboot and Clear_Errors. Decode accepts any length that
// holds the fields it reads. Reads that only 0.5.x has (0x04, 0x05, 0x15, 0x1D) are typed on
// 0.5.x only; on 0.6 those ids mean other things and decode as Unknown.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <wheg/core/expected.hpp>
#include <wheg/hardware/can_frame.hpp>

namespace wheg::hardware::cansimple {

enum class Firmware { v0_5, v0_6 };
std::string_view to_string(Firmware firmware);  // "0.5", "0.6"
Expected<Firmware> parse_firmware(std::string_view text);

inline constexpr std::uint8_t kNodeIdMax = 0x3F;
inline constexpr std::uint8_t kCmdIdMax = 0x1F;

namespace cmd {
inline constexpr std::uint8_t heartbeat = 0x01;
inline constexpr std::uint8_t estop = 0x02;
inline constexpr std::uint8_t get_error = 0x03;             // Get_Motor_Error on 0.5.x
inline constexpr std::uint8_t get_encoder_error = 0x04;     // 0.5.x only
inline constexpr std::uint8_t get_sensorless_error = 0x05;  // 0.5.x only
inline constexpr std::uint8_t set_axis_state = 0x07;
inline constexpr std::uint8_t get_encoder_estimates = 0x09;
inline constexpr std::uint8_t get_encoder_count = 0x0A;
inline constexpr std::uint8_t set_controller_mode = 0x0B;
inline constexpr std::uint8_t set_input_pos = 0x0C;
inline constexpr std::uint8_t set_input_vel = 0x0D;
inline constexpr std::uint8_t set_input_torque = 0x0E;
inline constexpr std::uint8_t set_limits = 0x0F;
inline constexpr std::uint8_t get_iq = 0x14;
inline constexpr std::uint8_t get_sensorless_estimates = 0x15;  // 0.5.x only
inline constexpr std::uint8_t reboot = 0x16;
inline constexpr std::uint8_t get_bus_voltage_current = 0x17;
inline constexpr std::uint8_t clear_errors = 0x18;
inline constexpr std::uint8_t get_controller_error = 0x1D;  // 0.5.x only
}  // namespace cmd

constexpr std::uint32_t frame_id(std::uint8_t node_id, std::uint8_t cmd_id) {
  return (static_cast<std::uint32_t>(node_id) << 5) | (cmd_id & kCmdIdMax);
}
constexpr std::uint8_t node_of(std::uint32_t id) {
  return static_cast<std::uint8_t>((id >> 5) & kNodeIdMax);
}
constexpr std::uint8_t cmd_of(std::uint32_t id) {
  return static_cast<std::uint8_t>(id & kCmdIdMax);
}

// ODrive axis states (the same numbers in 0.5.x and 0.6).
namespace axis_state {
inline constexpr std::uint8_t undefined = 0;
inline constexpr std::uint8_t idle = 1;
inline constexpr std::uint8_t startup_sequence = 2;
inline constexpr std::uint8_t full_calibration_sequence = 3;
inline constexpr std::uint8_t motor_calibration = 4;
inline constexpr std::uint8_t encoder_index_search = 6;
inline constexpr std::uint8_t encoder_offset_calibration = 7;
inline constexpr std::uint8_t closed_loop_control = 8;
}  // namespace axis_state
std::string axis_state_name(std::uint32_t state);  // "CLOSED_LOOP_CONTROL", "state 42"

namespace control_mode {
inline constexpr std::uint32_t torque = 1;
inline constexpr std::uint32_t velocity = 2;
inline constexpr std::uint32_t position = 3;
}  // namespace control_mode
namespace input_mode {
inline constexpr std::uint32_t passthrough = 1;
inline constexpr std::uint32_t vel_ramp = 2;
inline constexpr std::uint32_t pos_filter = 3;
inline constexpr std::uint32_t trap_traj = 5;
}  // namespace input_mode

// Axis error bits of firmware 0.5.x that the emulator raises (ODrive's axis.error enum).
namespace axis_error_0_5 {
inline constexpr std::uint32_t invalid_state = 0x1;
inline constexpr std::uint32_t motor_failed = 0x40;
inline constexpr std::uint32_t watchdog_timer_expired = 0x800;
inline constexpr std::uint32_t estop_requested = 0x4000;
}  // namespace axis_error_0_5

// ---- messages ----------------------------------------------------------------------------

struct Heartbeat {  // axis -> host, cyclic
  std::uint32_t axis_error = 0;
  std::uint8_t axis_state = 0;
  // 0.5.x only: non-zero when the motor / encoder / controller has an error.
  std::uint8_t motor_flags = 0;
  std::uint8_t encoder_flags = 0;
  std::uint8_t controller_flags = 0;  // bits 0-6 (bit 0: error); bit 7 is trajectory_done
  std::uint8_t procedure_result = 0;  // 0.6 only
  bool trajectory_done = false;
  bool operator==(const Heartbeat&) const = default;
};
struct Estop {  // host -> axis
  bool operator==(const Estop&) const = default;
};
struct MotorError {  // 0.5.x reply to Get_Motor_Error
  std::uint64_t motor_error = 0;
  bool operator==(const MotorError&) const = default;
};
struct ErrorStatus {  // 0.6 reply to Get_Error
  std::uint32_t active_errors = 0;
  std::uint32_t disarm_reason = 0;
  bool operator==(const ErrorStatus&) const = default;
};
struct SetAxisState {
  std::uint32_t requested_state = 0;
  bool operator==(const SetAxisState&) const = default;
};
struct EncoderEstimates {  // axis -> host, cyclic or on request
  float pos_rev = 0.0f;
  float vel_rev_s = 0.0f;
  bool operator==(const EncoderEstimates&) const = default;
};
struct EncoderError {  // 0.5.x
  std::uint32_t encoder_error = 0;
  bool operator==(const EncoderError&) const = default;
};
struct SensorlessError {  // 0.5.x
  std::uint32_t sensorless_error = 0;
  bool operator==(const SensorlessError&) const = default;
};
struct EncoderCount {
  std::int32_t shadow_count = 0;  // counts since start-up
  std::int32_t count_in_cpr = 0;  // 0 .. cpr-1
  bool operator==(const EncoderCount&) const = default;
};
struct SensorlessEstimates {  // 0.5.x
  float pos_rev = 0.0f;
  float vel_rev_s = 0.0f;
  bool operator==(const SensorlessEstimates&) const = default;
};
struct ControllerError {  // 0.5.x
  std::uint32_t controller_error = 0;
  bool operator==(const ControllerError&) const = default;
};
struct SetControllerMode {
  std::uint32_t control_mode = 0;
  std::uint32_t input_mode = 0;
  bool operator==(const SetControllerMode&) const = default;
};
// Feed-forwards travel as integers in units of 0.001 rev/s and 0.001 N m.
struct SetInputPos {
  float pos_rev = 0.0f;
  std::int16_t vel_ff_mrev_s = 0;
  std::int16_t torque_ff_mnm = 0;
  bool operator==(const SetInputPos&) const = default;

  // Rounds the feed-forwards to the wire's resolution and saturates them at its range.
  static SetInputPos make(double pos_rev, double vel_ff_rev_s, double torque_ff_nm);
  double vel_ff_rev_s() const { return vel_ff_mrev_s * 1e-3; }
  double torque_ff_nm() const { return torque_ff_mnm * 1e-3; }
};
struct SetInputVel {
  float vel_rev_s = 0.0f;
  float torque_ff_nm = 0.0f;
  bool operator==(const SetInputVel&) const = default;
};
struct SetInputTorque {
  float torque_nm = 0.0f;
  bool operator==(const SetInputTorque&) const = default;
};
struct SetLimits {
  float vel_limit_rev_s = 0.0f;
  float current_limit_a = 0.0f;
  bool operator==(const SetLimits&) const = default;
};
struct Iq {
  float setpoint_a = 0.0f;
  float measured_a = 0.0f;
  bool operator==(const Iq&) const = default;
};
struct Reboot {
  std::uint8_t action = 0;  // 0.6: 0 reboot, 1 save configuration, 2 erase configuration
  bool operator==(const Reboot&) const = default;
};
struct BusVoltageCurrent {
  float voltage_v = 0.0f;
  float current_a = 0.0f;
  bool operator==(const BusVoltageCurrent&) const = default;
};
struct ClearErrors {
  std::uint8_t identify = 0;  // 0.6: non-zero also blinks the LED
  bool operator==(const ClearErrors&) const = default;
};
// A read: a remote frame, or (as the firmware also accepts) an empty data frame of a Get_
// command.
struct Request {
  std::uint8_t cmd_id = 0;
  bool operator==(const Request&) const = default;
};
// Any command id this codec does not type (anticogging, trajectory limits, gains...).
struct Unknown {
  std::uint8_t cmd_id = 0;
  bool rtr = false;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, kCanMaxDlc> data{};
  bool operator==(const Unknown&) const = default;
};

using Body =
    std::variant<Heartbeat, Estop, MotorError, ErrorStatus, SetAxisState, EncoderEstimates,
                 SetControllerMode, SetInputPos, SetInputVel, SetInputTorque, SetLimits, Iq, Reboot,
                 BusVoltageCurrent, ClearErrors, Request, Unknown, EncoderError, SensorlessError,
                 EncoderCount, SensorlessEstimates, ControllerError>;

// True for what an axis sends (cyclic messages and replies to reads), false for commands.
bool is_axis_message(const Body& body);

struct Message {
  std::uint8_t node_id = 0;
  Body body{};
  bool operator==(const Message&) const = default;
};

// The command id a body travels under.
std::uint8_t cmd_id_of(const Body& body);
// "Heartbeat", "Set_Input_Pos", ... (0x003 is "Get_Motor_Error" on 0.5.x, "Get_Error" on 0.6).
std::string_view name_of(std::uint8_t cmd_id, Firmware firmware);

// Frame for a message. Pure and total: every message has a frame. A node id above 0x3F is
// a programming error (asserted).
CanFrame encode(const Message& message, Firmware firmware);

// Message for a frame. Fails on extended identifiers (not CANSimple) and on a data length
// too short for the message's fields; the error names the message, the node and the length.
Expected<Message> decode(const CanFrame& frame, Firmware firmware);

// One line for humans: "Set_Input_Pos pos=1.2500 rev vel_ff=0.120 rev/s torque_ff=0.000 N m".
std::string describe(const Message& message, Firmware firmware);

}  // namespace wheg::hardware::cansimple
