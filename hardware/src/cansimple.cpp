#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>

#include <wheg/hardware/cansimple.hpp>

namespace wheg::hardware::cansimple {
namespace {

using Bytes = std::array<std::uint8_t, kCanMaxDlc>;

void put_u8(Bytes& b, std::size_t at, std::uint8_t v) {
  b[at] = v;
}
void put_u16(Bytes& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(Bytes& b, std::size_t at, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(Bytes& b, std::size_t at, float v) {
  put_u32(b, at, std::bit_cast<std::uint32_t>(v));
}
void put_i16(Bytes& b, std::size_t at, std::int16_t v) {
  put_u16(b, at, static_cast<std::uint16_t>(v));
}

std::uint8_t get_u8(const Bytes& b, std::size_t at) {
  return b[at];
}
std::uint16_t get_u16(const Bytes& b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
std::uint32_t get_u32(const Bytes& b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
float get_f32(const Bytes& b, std::size_t at) {
  return std::bit_cast<float>(get_u32(b, at));
}
std::int16_t get_i16(const Bytes& b, std::size_t at) {
  return static_cast<std::int16_t>(get_u16(b, at));
}

std::int16_t to_milli(double x) {
  if (!std::isfinite(x)) return 0;
  const double m = std::round(x * 1000.0);
  if (m > 32767.0) return 32767;
  if (m < -32767.0) return -32767;
  return static_cast<std::int16_t>(m);
}

bool is_getter(std::uint8_t c) {
  return c == cmd::get_error || c == cmd::get_encoder_estimates || c == cmd::get_iq ||
         c == cmd::get_bus_voltage_current || c == 0x04 || c == 0x05 || c == 0x0A || c == 0x15 ||
         c == 0x1C || c == 0x1D;
}

struct Encoded {
  std::uint8_t dlc = 0;
  Bytes data{};
  bool rtr = false;
};

// Every message with a payload travels with DLC 8 (ODrive's table), padded with zeros.
constexpr std::uint8_t kPayloadDlc = 8;

Encoded u32_payload(std::uint32_t v) {
  Encoded e{kPayloadDlc, {}, false};
  put_u32(e.data, 0, v);
  return e;
}
Encoded f32_pair(float a, float b) {
  Encoded e{kPayloadDlc, {}, false};
  put_f32(e.data, 0, a);
  put_f32(e.data, 4, b);
  return e;
}

struct Encoder {
  Firmware fw;
  Encoded operator()(const Heartbeat& m) const {
    Encoded e{8, {}, false};
    put_u32(e.data, 0, m.axis_error);
    put_u8(e.data, 4, m.axis_state);
    if (fw == Firmware::v0_5) {
      put_u8(e.data, 5, m.motor_flags);
      put_u8(e.data, 6, m.encoder_flags);
      put_u8(
          e.data, 7,
          static_cast<std::uint8_t>((m.controller_flags & 0x7F) | (m.trajectory_done ? 0x80 : 0)));
    } else {
      put_u8(e.data, 5, m.procedure_result);
      put_u8(e.data, 6, m.trajectory_done ? 1 : 0);
    }
    return e;
  }
  Encoded operator()(const Estop&) const { return {0, {}, false}; }
  Encoded operator()(const MotorError& m) const {
    Encoded e{8, {}, false};
    put_u64(e.data, 0, m.motor_error);
    return e;
  }
  Encoded operator()(const ErrorStatus& m) const {
    Encoded e{8, {}, false};
    put_u32(e.data, 0, m.active_errors);
    put_u32(e.data, 4, m.disarm_reason);
    return e;
  }
  Encoded operator()(const SetAxisState& m) const { return u32_payload(m.requested_state); }
  Encoded operator()(const EncoderError& m) const { return u32_payload(m.encoder_error); }
  Encoded operator()(const SensorlessError& m) const { return u32_payload(m.sensorless_error); }
  Encoded operator()(const ControllerError& m) const { return u32_payload(m.controller_error); }
  Encoded operator()(const EncoderCount& m) const {
    Encoded e{kPayloadDlc, {}, false};
    put_u32(e.data, 0, static_cast<std::uint32_t>(m.shadow_count));
    put_u32(e.data, 4, static_cast<std::uint32_t>(m.count_in_cpr));
    return e;
  }
  Encoded operator()(const SensorlessEstimates& m) const {
    return f32_pair(m.pos_rev, m.vel_rev_s);
  }
  Encoded operator()(const EncoderEstimates& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.pos_rev);
    put_f32(e.data, 4, m.vel_rev_s);
    return e;
  }
  Encoded operator()(const SetControllerMode& m) const {
    Encoded e{8, {}, false};
    put_u32(e.data, 0, m.control_mode);
    put_u32(e.data, 4, m.input_mode);
    return e;
  }
  Encoded operator()(const SetInputPos& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.pos_rev);
    put_i16(e.data, 4, m.vel_ff_mrev_s);
    put_i16(e.data, 6, m.torque_ff_mnm);
    return e;
  }
  Encoded operator()(const SetInputVel& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.vel_rev_s);
    put_f32(e.data, 4, m.torque_ff_nm);
    return e;
  }
  Encoded operator()(const SetInputTorque& m) const {
    return u32_payload(std::bit_cast<std::uint32_t>(m.torque_nm));
  }
  Encoded operator()(const SetLimits& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.vel_limit_rev_s);
    put_f32(e.data, 4, m.current_limit_a);
    return e;
  }
  Encoded operator()(const Iq& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.setpoint_a);
    put_f32(e.data, 4, m.measured_a);
    return e;
  }
  Encoded operator()(const Reboot& m) const {
    if (fw == Firmware::v0_5) return {0, {}, false};
    Encoded e{1, {}, false};
    put_u8(e.data, 0, m.action);
    return e;
  }
  Encoded operator()(const BusVoltageCurrent& m) const {
    Encoded e{8, {}, false};
    put_f32(e.data, 0, m.voltage_v);
    put_f32(e.data, 4, m.current_a);
    return e;
  }
  Encoded operator()(const ClearErrors& m) const {
    if (fw == Firmware::v0_5) return {0, {}, false};
    Encoded e{1, {}, false};
    put_u8(e.data, 0, m.identify);
    return e;
  }
  // A read asks with the length of the reply, as ODrive's table lists it.
  Encoded operator()(const Request&) const { return {kPayloadDlc, {}, true}; }
  Encoded operator()(const Unknown& m) const {
    Encoded e{m.dlc > kCanMaxDlc ? kCanMaxDlc : m.dlc, {}, m.rtr};
    if (!m.rtr) {
      for (std::size_t i = 0; i < e.dlc; ++i) e.data[i] = m.data[i];
    }
    return e;
  }
};

struct CmdOf {
  std::uint8_t operator()(const Heartbeat&) const { return cmd::heartbeat; }
  std::uint8_t operator()(const Estop&) const { return cmd::estop; }
  std::uint8_t operator()(const MotorError&) const { return cmd::get_error; }
  std::uint8_t operator()(const ErrorStatus&) const { return cmd::get_error; }
  std::uint8_t operator()(const SetAxisState&) const { return cmd::set_axis_state; }
  std::uint8_t operator()(const EncoderEstimates&) const { return cmd::get_encoder_estimates; }
  std::uint8_t operator()(const SetControllerMode&) const { return cmd::set_controller_mode; }
  std::uint8_t operator()(const SetInputPos&) const { return cmd::set_input_pos; }
  std::uint8_t operator()(const SetInputVel&) const { return cmd::set_input_vel; }
  std::uint8_t operator()(const SetInputTorque&) const { return cmd::set_input_torque; }
  std::uint8_t operator()(const SetLimits&) const { return cmd::set_limits; }
  std::uint8_t operator()(const Iq&) const { return cmd::get_iq; }
  std::uint8_t operator()(const Reboot&) const { return cmd::reboot; }
  std::uint8_t operator()(const BusVoltageCurrent&) const { return cmd::get_bus_voltage_current; }
  std::uint8_t operator()(const ClearErrors&) const { return cmd::clear_errors; }
  std::uint8_t operator()(const Request& m) const { return m.cmd_id; }
  std::uint8_t operator()(const Unknown& m) const { return m.cmd_id; }
  std::uint8_t operator()(const EncoderError&) const { return cmd::get_encoder_error; }
  std::uint8_t operator()(const SensorlessError&) const { return cmd::get_sensorless_error; }
  std::uint8_t operator()(const EncoderCount&) const { return cmd::get_encoder_count; }
  std::uint8_t operator()(const SensorlessEstimates&) const {
    return cmd::get_sensorless_estimates;
  }
  std::uint8_t operator()(const ControllerError&) const { return cmd::get_controller_error; }
};

std::string hex32(std::uint64_t v, int digits) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%0*llX", digits, static_cast<unsigned long long>(v));
  return buf;
}

std::string fmt(const char* format, double a) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

}  // namespace

std::string_view to_string(Firmware firmware) {
  return firmware == Firmware::v0_5 ? "0.5" : "0.6";
}

Expected<Firmware> parse_firmware(std::string_view text) {
  if (text == "0.5" || text == "0.5.x" || text == "v0.5") return Firmware::v0_5;
  if (text == "0.6" || text == "0.6.x" || text == "v0.6") return Firmware::v0_6;
  return Error{"must be 0.5 or 0.6 (got \"" + std::string(text) + "\")", "firmware"};
}

std::string axis_state_name(std::uint32_t state) {
  switch (state) {
    case axis_state::undefined:
      return "UNDEFINED";
    case axis_state::idle:
      return "IDLE";
    case axis_state::startup_sequence:
      return "STARTUP_SEQUENCE";
    case axis_state::full_calibration_sequence:
      return "FULL_CALIBRATION_SEQUENCE";
    case axis_state::motor_calibration:
      return "MOTOR_CALIBRATION";
    case axis_state::encoder_index_search:
      return "ENCODER_INDEX_SEARCH";
    case axis_state::encoder_offset_calibration:
      return "ENCODER_OFFSET_CALIBRATION";
    case axis_state::closed_loop_control:
      return "CLOSED_LOOP_CONTROL";
    case 9:
      return "LOCKIN_SPIN";
    case 10:
      return "ENCODER_DIR_FIND";
    case 11:
      return "HOMING";
    case 12:
      return "ENCODER_HALL_POLARITY_CALIBRATION";
    case 13:
      return "ENCODER_HALL_PHASE_CALIBRATION";
    default:
      return "state " + std::to_string(state);
  }
}

SetInputPos SetInputPos::make(double pos_rev, double vel_ff_rev_s, double torque_ff_nm) {
  return {static_cast<float>(pos_rev), to_milli(vel_ff_rev_s), to_milli(torque_ff_nm)};
}

std::uint8_t cmd_id_of(const Body& body) {
  return std::visit(CmdOf{}, body);
}

bool is_axis_message(const Body& body) {
  return std::holds_alternative<Heartbeat>(body) ||
         std::holds_alternative<EncoderEstimates>(body) || std::holds_alternative<Iq>(body) ||
         std::holds_alternative<BusVoltageCurrent>(body) ||
         std::holds_alternative<MotorError>(body) || std::holds_alternative<ErrorStatus>(body) ||
         std::holds_alternative<EncoderError>(body) ||
         std::holds_alternative<SensorlessError>(body) ||
         std::holds_alternative<EncoderCount>(body) ||
         std::holds_alternative<SensorlessEstimates>(body) ||
         std::holds_alternative<ControllerError>(body);
}

std::string_view name_of(std::uint8_t cmd_id, Firmware firmware) {
  switch (cmd_id) {
    case 0x00:
      return "CANopen_NMT";
    case cmd::heartbeat:
      return "Heartbeat";
    case cmd::estop:
      return "Estop";
    case cmd::get_error:
      return firmware == Firmware::v0_5 ? "Get_Motor_Error" : "Get_Error";
    case 0x04:
      return firmware == Firmware::v0_5 ? "Get_Encoder_Error" : "RxSdo";
    case 0x05:
      return firmware == Firmware::v0_5 ? "Get_Sensorless_Error" : "TxSdo";
    case 0x06:
      return firmware == Firmware::v0_5 ? "Set_Axis_Node_ID" : "Address";
    case cmd::set_axis_state:
      return "Set_Axis_State";
    case 0x08:
      return firmware == Firmware::v0_5 ? "Set_Axis_Startup_Config" : "Unknown";
    case cmd::get_encoder_estimates:
      return "Get_Encoder_Estimates";
    case 0x0A:
      return "Get_Encoder_Count";
    case cmd::set_controller_mode:
      return "Set_Controller_Mode";
    case cmd::set_input_pos:
      return "Set_Input_Pos";
    case cmd::set_input_vel:
      return "Set_Input_Vel";
    case cmd::set_input_torque:
      return "Set_Input_Torque";
    case cmd::set_limits:
      return "Set_Limits";
    case 0x10:
      return "Start_Anticogging";
    case 0x11:
      return "Set_Traj_Vel_Limit";
    case 0x12:
      return "Set_Traj_Accel_Limits";
    case 0x13:
      return "Set_Traj_Inertia";
    case cmd::get_iq:
      return "Get_Iq";
    case 0x15:
      return firmware == Firmware::v0_5 ? "Get_Sensorless_Estimates" : "Get_Temperature";
    case cmd::reboot:
      return "Reboot";
    case cmd::get_bus_voltage_current:
      return "Get_Bus_Voltage_Current";
    case cmd::clear_errors:
      return "Clear_Errors";
    case 0x19:
      return "Set_Linear_Count";
    case 0x1A:
      return "Set_Pos_Gain";
    case 0x1B:
      return "Set_Vel_Gains";
    case 0x1C:
      return firmware == Firmware::v0_5 ? "Get_ADC_Voltage" : "Get_Torques";
    case 0x1D:
      return firmware == Firmware::v0_5 ? "Get_Controller_Error" : "Get_Powers";
    case 0x1F:
      return "Enter_DFU_Mode";
    default:
      return "Unknown";
  }
}

CanFrame encode(const Message& message, Firmware firmware) {
  assert(message.node_id <= kNodeIdMax && "CANSimple node ids are 0..0x3F");
  const Encoded e = std::visit(Encoder{firmware}, message.body);
  const std::uint32_t id = frame_id(message.node_id, cmd_id_of(message.body));
  if (e.rtr) return CanFrame::remote(id, e.dlc);
  return CanFrame::make(id, e.dlc, e.data);
}

Expected<Message> decode(const CanFrame& frame, Firmware firmware) {
  if (frame.extended) {
    return Error{"extended id " + hex32(frame.id, 8) + " is not CANSimple (11-bit ids only)",
                 "frame"};
  }
  if (frame.id > kStandardIdMax || frame.dlc > kCanMaxDlc) {
    return Error{"invalid frame " + to_string(frame), "frame"};
  }
  Message m;
  m.node_id = node_of(frame.id);
  const std::uint8_t c = cmd_of(frame.id);
  const Bytes& d = frame.data;

  if (frame.rtr || (frame.dlc == 0 && is_getter(c))) {
    m.body = Request{c};
    return m;
  }
  auto need = [&](std::uint8_t bytes) -> std::optional<Error> {
    if (frame.dlc >= bytes) return std::nullopt;
    return Error{std::string(name_of(c, firmware)) + " from node " + hex32(m.node_id, 2) +
                     " needs " + std::to_string(bytes) + " bytes, got " + std::to_string(frame.dlc),
                 "frame"};
  };

  const bool v05 = firmware == Firmware::v0_5;
  switch (c) {
    case cmd::get_encoder_error:
      if (!v05) break;
      if (auto e = need(4)) return *e;
      m.body = EncoderError{get_u32(d, 0)};
      return m;
    case cmd::get_sensorless_error:
      if (!v05) break;
      if (auto e = need(4)) return *e;
      m.body = SensorlessError{get_u32(d, 0)};
      return m;
    case cmd::get_controller_error:
      if (!v05) break;
      if (auto e = need(4)) return *e;
      m.body = ControllerError{get_u32(d, 0)};
      return m;
    case cmd::get_encoder_count:
      if (auto e = need(8)) return *e;
      m.body = EncoderCount{static_cast<std::int32_t>(get_u32(d, 0)),
                            static_cast<std::int32_t>(get_u32(d, 4))};
      return m;
    case cmd::get_sensorless_estimates:
      if (!v05) break;
      if (auto e = need(8)) return *e;
      m.body = SensorlessEstimates{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::heartbeat: {
      if (auto e = need(5)) return *e;
      Heartbeat h;
      h.axis_error = get_u32(d, 0);
      h.axis_state = get_u8(d, 4);
      if (firmware == Firmware::v0_5) {
        h.motor_flags = get_u8(d, 5);
        h.encoder_flags = get_u8(d, 6);
        h.controller_flags = static_cast<std::uint8_t>(get_u8(d, 7) & 0x7F);
        h.trajectory_done = (get_u8(d, 7) & 0x80) != 0;
      } else {
        h.procedure_result = get_u8(d, 5);
        h.trajectory_done = (get_u8(d, 6) & 0x01) != 0;
      }
      m.body = h;
      return m;
    }
    case cmd::estop:
      m.body = Estop{};
      return m;
    case cmd::get_error:
      if (auto e = need(8)) return *e;
      if (firmware == Firmware::v0_5) {
        m.body = MotorError{get_u64(d, 0)};
      } else {
        m.body = ErrorStatus{get_u32(d, 0), get_u32(d, 4)};
      }
      return m;
    case cmd::set_axis_state:
      if (auto e = need(4)) return *e;
      m.body = SetAxisState{get_u32(d, 0)};
      return m;
    case cmd::get_encoder_estimates:
      if (auto e = need(8)) return *e;
      m.body = EncoderEstimates{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::set_controller_mode:
      if (auto e = need(8)) return *e;
      m.body = SetControllerMode{get_u32(d, 0), get_u32(d, 4)};
      return m;
    case cmd::set_input_pos:
      if (auto e = need(8)) return *e;
      m.body = SetInputPos{get_f32(d, 0), get_i16(d, 4), get_i16(d, 6)};
      return m;
    case cmd::set_input_vel:
      if (auto e = need(8)) return *e;
      m.body = SetInputVel{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::set_input_torque:
      if (auto e = need(4)) return *e;
      m.body = SetInputTorque{get_f32(d, 0)};
      return m;
    case cmd::set_limits:
      if (auto e = need(8)) return *e;
      m.body = SetLimits{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::get_iq:
      if (auto e = need(8)) return *e;
      m.body = Iq{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::reboot:
      if (firmware == Firmware::v0_6 && frame.dlc >= 1) {
        m.body = Reboot{get_u8(d, 0)};
      } else {
        m.body = Reboot{};
      }
      return m;
    case cmd::get_bus_voltage_current:
      if (auto e = need(8)) return *e;
      m.body = BusVoltageCurrent{get_f32(d, 0), get_f32(d, 4)};
      return m;
    case cmd::clear_errors:
      if (firmware == Firmware::v0_6 && frame.dlc >= 1) {
        m.body = ClearErrors{get_u8(d, 0)};
      } else {
        m.body = ClearErrors{};
      }
      return m;
    default:
      break;
  }
  Unknown u;
  u.cmd_id = c;
  u.dlc = frame.dlc;
  u.data = frame.data;
  m.body = u;
  return m;
}

namespace {

struct Describer {
  Firmware fw;
  std::string operator()(const Heartbeat& h) const {
    std::string s =
        "Heartbeat state=" + axis_state_name(h.axis_state) + " error=" + hex32(h.axis_error, 8);
    if (fw == Firmware::v0_5) {
      s += " flags motor=" + std::to_string(h.motor_flags) +
           " encoder=" + std::to_string(h.encoder_flags) +
           " controller=" + std::to_string(h.controller_flags);
    } else {
      s += " procedure_result=" + std::to_string(h.procedure_result);
    }
    s += h.trajectory_done ? " trajectory_done" : "";
    return s;
  }
  std::string operator()(const Estop&) const { return "Estop"; }
  std::string operator()(const MotorError& m) const {
    return "Get_Motor_Error motor_error=" + hex32(m.motor_error, 16);
  }
  std::string operator()(const ErrorStatus& m) const {
    return "Get_Error active_errors=" + hex32(m.active_errors, 8) +
           " disarm_reason=" + hex32(m.disarm_reason, 8);
  }
  std::string operator()(const SetAxisState& m) const {
    return "Set_Axis_State " + axis_state_name(m.requested_state);
  }
  std::string operator()(const EncoderEstimates& m) const {
    return "Get_Encoder_Estimates pos=" + fmt("%.4f", m.pos_rev) +
           " rev vel=" + fmt("%.4f", m.vel_rev_s) + " rev/s";
  }
  std::string operator()(const EncoderError& m) const {
    return "Get_Encoder_Error encoder_error=" + hex32(m.encoder_error, 8);
  }
  std::string operator()(const SensorlessError& m) const {
    return "Get_Sensorless_Error sensorless_error=" + hex32(m.sensorless_error, 8);
  }
  std::string operator()(const ControllerError& m) const {
    return "Get_Controller_Error controller_error=" + hex32(m.controller_error, 8);
  }
  std::string operator()(const EncoderCount& m) const {
    return "Get_Encoder_Count shadow_count=" + std::to_string(m.shadow_count) +
           " count_in_cpr=" + std::to_string(m.count_in_cpr);
  }
  std::string operator()(const SensorlessEstimates& m) const {
    return "Get_Sensorless_Estimates pos=" + fmt("%.4f", m.pos_rev) +
           " rev vel=" + fmt("%.4f", m.vel_rev_s) + " rev/s";
  }
  std::string operator()(const SetControllerMode& m) const {
    return "Set_Controller_Mode control_mode=" + std::to_string(m.control_mode) +
           " input_mode=" + std::to_string(m.input_mode);
  }
  std::string operator()(const SetInputPos& m) const {
    return "Set_Input_Pos pos=" + fmt("%.4f", m.pos_rev) +
           " rev vel_ff=" + fmt("%.3f", m.vel_ff_rev_s()) +
           " rev/s torque_ff=" + fmt("%.3f", m.torque_ff_nm()) + " N m";
  }
  std::string operator()(const SetInputVel& m) const {
    return "Set_Input_Vel vel=" + fmt("%.4f", m.vel_rev_s) +
           " rev/s torque_ff=" + fmt("%.3f", m.torque_ff_nm) + " N m";
  }
  std::string operator()(const SetInputTorque& m) const {
    return "Set_Input_Torque torque=" + fmt("%.4f", m.torque_nm) + " N m";
  }
  std::string operator()(const SetLimits& m) const {
    return "Set_Limits vel_limit=" + fmt("%.3f", m.vel_limit_rev_s) +
           " rev/s current_limit=" + fmt("%.3f", m.current_limit_a) + " A";
  }
  std::string operator()(const Iq& m) const {
    return "Get_Iq setpoint=" + fmt("%.3f", m.setpoint_a) +
           " A measured=" + fmt("%.3f", m.measured_a) + " A";
  }
  std::string operator()(const Reboot& m) const {
    return fw == Firmware::v0_6 ? "Reboot action=" + std::to_string(m.action) : "Reboot";
  }
  std::string operator()(const BusVoltageCurrent& m) const {
    return "Get_Bus_Voltage_Current " + fmt("%.2f", m.voltage_v) + " V " +
           fmt("%.3f", m.current_a) + " A";
  }
  std::string operator()(const ClearErrors& m) const {
    return fw == Firmware::v0_6 ? "Clear_Errors identify=" + std::to_string(m.identify)
                                : "Clear_Errors";
  }
  std::string operator()(const Request& m) const {
    return "request " + std::string(name_of(m.cmd_id, fw));
  }
  std::string operator()(const Unknown& m) const {
    std::string s = std::string(name_of(m.cmd_id, fw)) + " (cmd " + hex32(m.cmd_id, 2) + ")";
    if (m.rtr) return s + " request";
    s += " [";
    for (std::size_t i = 0; i < m.dlc && i < kCanMaxDlc; ++i) {
      char b[4];
      std::snprintf(b, sizeof b, "%02X", m.data[i]);
      s += b;
    }
    return s + "]";
  }
};

}  // namespace

std::string describe(const Message& message, Firmware firmware) {
  return std::visit(Describer{firmware}, message.body);
}

}  // namespace wheg::hardware::cansimple
