#include <array>
#include <bit>
#include <cstdio>
#include <string>

#include <wheg/hardware/cansimple_spec.hpp>

namespace wheg::hardware::cansimple::spec {
namespace {

using enum Type;
using enum Sender;

// Signals per message (start bit, length, type, factor), as the ODrive table gives them.
constexpr std::array<Signal, 6> kHeartbeat{{{"Axis_Error", 0, 32, unsigned_int, 1},
                                            {"Axis_State", 32, 8, unsigned_int, 1},
                                            {"Motor_Error_Flag", 40, 1, unsigned_int, 1},
                                            {"Encoder_Error_Flag", 48, 1, unsigned_int, 1},
                                            {"Controller_Error_Flag", 56, 1, unsigned_int, 1},
                                            {"Trajectory_Done_Flag", 63, 1, unsigned_int, 1}}};
constexpr std::array<Signal, 1> kMotorError{{{"Motor_Error", 0, 64, unsigned_int, 1}}};
constexpr std::array<Signal, 1> kEncoderError{{{"Encoder_Error", 0, 32, unsigned_int, 1}}};
constexpr std::array<Signal, 1> kSensorlessError{{{"Sensorless_Error", 0, 32, unsigned_int, 1}}};
constexpr std::array<Signal, 1> kNodeId{{{"Axis_Node_ID", 0, 32, unsigned_int, 1}}};
constexpr std::array<Signal, 1> kAxisState{{{"Axis_Requested_State", 0, 32, unsigned_int, 1}}};
constexpr std::array<Signal, 2> kEncoderEstimates{
    {{"Pos_Estimate", 0, 32, float32, 1}, {"Vel_Estimate", 32, 32, float32, 1}}};
constexpr std::array<Signal, 2> kEncoderCount{
    {{"Shadow_Count", 0, 32, signed_int, 1}, {"Count_in_CPR", 32, 32, signed_int, 1}}};
constexpr std::array<Signal, 2> kControllerModes{
    {{"Control_Mode", 0, 32, signed_int, 1}, {"Input_Mode", 32, 32, signed_int, 1}}};
constexpr std::array<Signal, 3> kInputPos{{{"Input_Pos", 0, 32, float32, 1},
                                           {"Vel_FF", 32, 16, signed_int, 0.001},
                                           {"Torque_FF", 48, 16, signed_int, 0.001}}};
constexpr std::array<Signal, 2> kInputVel{
    {{"Input_Vel", 0, 32, float32, 1}, {"Input_Torque_FF", 32, 32, float32, 1}}};
constexpr std::array<Signal, 1> kInputTorque{{{"Input_Torque", 0, 32, float32, 1}}};
constexpr std::array<Signal, 2> kLimits{
    {{"Velocity_Limit", 0, 32, float32, 1}, {"Current_Limit", 32, 32, float32, 1}}};
constexpr std::array<Signal, 1> kTrajVelLimit{{{"Traj_Vel_Limit", 0, 32, float32, 1}}};
constexpr std::array<Signal, 2> kTrajAccelLimits{
    {{"Traj_Accel_Limit", 0, 32, float32, 1}, {"Traj_Decel_Limit", 32, 32, float32, 1}}};
constexpr std::array<Signal, 1> kTrajInertia{{{"Traj_Inertia", 0, 32, float32, 1}}};
constexpr std::array<Signal, 2> kIq{
    {{"Iq_Setpoint", 0, 32, float32, 1}, {"Iq_Measured", 32, 32, float32, 1}}};
constexpr std::array<Signal, 2> kSensorlessEstimates{
    {{"Sensorless_Pos_Estimate", 0, 32, float32, 1},
     {"Sensorless_Vel_Estimate", 32, 32, float32, 1}}};
constexpr std::array<Signal, 2> kBusVoltageCurrent{
    {{"Bus_Voltage", 0, 32, float32, 1}, {"Bus_Current", 32, 32, float32, 1}}};
constexpr std::array<Signal, 1> kLinearCount{{{"Position", 0, 32, signed_int, 1}}};
constexpr std::array<Signal, 1> kPosGain{{{"Pos_Gain", 0, 32, float32, 1}}};
constexpr std::array<Signal, 2> kVelGains{
    {{"Vel_Gain", 0, 32, float32, 1}, {"Vel_Integrator_Gain", 32, 32, float32, 1}}};
constexpr std::array<Signal, 1> kAdcVoltage{{{"ADC_Voltage", 0, 32, float32, 1}}};
constexpr std::array<Signal, 1> kControllerError{{{"Controller_Error", 0, 32, unsigned_int, 1}}};

// Messages without a payload (Estop, Reboot, ...) have DLC 0; every other one DLC 8, also
// single-value ones (their upper bytes are zero).
constexpr std::array<MessageSpec, 29> kMessages{{
    {0x01, "Heartbeat", axis, false, 8, kHeartbeat},
    {0x02, "Estop", host, false, 0, {}},
    {0x03, "Get_Motor_Error", axis, true, 8, kMotorError},
    {0x04, "Get_Encoder_Error", axis, true, 8, kEncoderError},
    {0x05, "Get_Sensorless_Error", axis, true, 8, kSensorlessError},
    {0x06, "Set_Axis_Node_ID", host, false, 8, kNodeId},
    {0x07, "Set_Axis_State", host, false, 8, kAxisState},
    {0x08, "Set_Axis_Startup_Config", host, false, 0, {}},  // not implemented in 0.5.6
    {0x09, "Get_Encoder_Estimates", axis, true, 8, kEncoderEstimates},
    {0x0A, "Get_Encoder_Count", axis, true, 8, kEncoderCount},
    {0x0B, "Set_Controller_Mode", host, false, 8, kControllerModes},
    {0x0C, "Set_Input_Pos", host, false, 8, kInputPos},
    {0x0D, "Set_Input_Vel", host, false, 8, kInputVel},
    {0x0E, "Set_Input_Torque", host, false, 8, kInputTorque},
    {0x0F, "Set_Limits", host, false, 8, kLimits},
    {0x10, "Start_Anticogging", host, false, 0, {}},
    {0x11, "Set_Traj_Vel_Limit", host, false, 8, kTrajVelLimit},
    {0x12, "Set_Traj_Accel_Limits", host, false, 8, kTrajAccelLimits},
    {0x13, "Set_Traj_Inertia", host, false, 8, kTrajInertia},
    {0x14, "Get_Iq", axis, true, 8, kIq},
    {0x15, "Get_Sensorless_Estimates", axis, true, 8, kSensorlessEstimates},
    {0x16, "Reboot", host, false, 0, {}},
    {0x17, "Get_Bus_Voltage_Current", axis, true, 8, kBusVoltageCurrent},
    {0x18, "Clear_Errors", host, false, 0, {}},
    {0x19, "Set_Linear_Count", host, false, 8, kLinearCount},
    {0x1A, "Set_Pos_Gain", host, false, 8, kPosGain},
    {0x1B, "Set_Vel_Gains", host, false, 8, kVelGains},
    // The host asks with a data frame carrying a GPIO number, not an RTR.
    {0x1C, "Get_ADC_Voltage", axis, false, 8, kAdcVoltage},
    {0x1D, "Get_Controller_Error", axis, true, 8, kControllerError},
}};

std::uint64_t payload(const CanFrame& frame) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < frame.dlc && i < kCanMaxDlc; ++i) {
    v |= static_cast<std::uint64_t>(frame.data[i]) << (8 * i);
  }
  return v;
}

std::uint64_t mask_of(const Signal& s) {
  const std::uint64_t ones = s.bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << s.bits) - 1;
  return ones << s.start_bit;
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%llX", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::span<const MessageSpec> messages_0_5_6() {
  return kMessages;
}

const MessageSpec* find_0_5_6(std::uint8_t cmd_id) {
  for (const auto& m : kMessages) {
    if (m.cmd_id == cmd_id) return &m;
  }
  return nullptr;
}

const Signal* find_signal(const MessageSpec& message, std::string_view name) {
  for (const auto& s : message.signals) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

double value_of(const Signal& signal, const CanFrame& frame) {
  const std::uint64_t raw = (payload(frame) & mask_of(signal)) >> signal.start_bit;
  switch (signal.type) {
    case Type::float32:
      return std::bit_cast<float>(static_cast<std::uint32_t>(raw));
    case Type::signed_int: {
      const std::uint64_t sign = std::uint64_t{1} << (signal.bits - 1);
      const auto v = static_cast<std::int64_t>((raw ^ sign)) - static_cast<std::int64_t>(sign);
      return static_cast<double>(v) * signal.factor;
    }
    case Type::unsigned_int:
      return static_cast<double>(raw) * signal.factor;
  }
  return 0.0;
}

Status check_frame(const CanFrame& frame, Sender from) {
  if (frame.extended || frame.id > kStandardIdMax) {
    return Error{"frame " + to_string(frame) + ": not a standard 11-bit id", "id"};
  }
  const auto cmd_id = static_cast<std::uint8_t>(frame.id & 0x1F);
  const MessageSpec* m = find_0_5_6(cmd_id);
  const std::string who = from == Sender::host ? "host" : "axis";
  if (m == nullptr) return Error{"cmd id " + hex(cmd_id) + " is not in the table", "id"};
  const std::string what =
      std::string(m->name) + " from the " + who + " (" + to_string(frame) + ")";
  if (frame.rtr) {
    if (from != Sender::host || !m->readable) return Error{what + ": not a read request", "rtr"};
  } else if (m->sender != from) {
    return Error{what + ": the " + who + " does not send this message", "sender"};
  }
  if (frame.dlc != m->dlc) {
    return Error{
        what + ": DLC " + std::to_string(frame.dlc) + ", the table says " + std::to_string(m->dlc),
        "dlc"};
  }
  if (frame.rtr) return {};
  std::uint64_t covered = 0;
  for (const auto& s : m->signals) covered |= mask_of(s);
  if (const std::uint64_t stray = payload(frame) & ~covered; stray != 0) {
    return Error{what + ": bits " + hex(stray) + " outside every signal", "layout"};
  }
  return {};
}

}  // namespace wheg::hardware::cansimple::spec
