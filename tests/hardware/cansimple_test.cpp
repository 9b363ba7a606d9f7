// CANSimple codec against facts.md section 4, byte for byte, in both firmware layouts.
// Expected bytes are written out by hand from the table (little-endian, IEEE-754 floats),
// never produced by the codec under test.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>

#include <wheg/hardware/cansimple.hpp>

namespace wheg::hardware::cansimple {
namespace {

using Bytes = std::array<std::uint8_t, 8>;

constexpr std::uint8_t kNode = 0x0A;  // id base 0x140

struct Vector {
  const char* name;
  Firmware fw;
  Message message;
  std::uint32_t id;
  bool rtr;
  std::uint8_t dlc;
  Bytes data;
};

Message msg(Body b) {
  return Message{kNode, std::move(b)};
}

Heartbeat hb_05() {
  Heartbeat h;
  h.axis_error = 0x12345678;
  h.axis_state = axis_state::closed_loop_control;
  h.motor_flags = 1;
  h.encoder_flags = 0;
  h.controller_flags = 1;
  h.trajectory_done = true;
  return h;
}

Heartbeat hb_06() {
  Heartbeat h;
  h.axis_error = 0x12345678;
  h.axis_state = axis_state::closed_loop_control;
  h.procedure_result = 2;
  h.trajectory_done = true;
  return h;
}

const Firmware v05 = Firmware::v0_5;
const Firmware v06 = Firmware::v0_6;

std::vector<Vector> vectors() {
  return {
      {"Heartbeat 0.5",
       v05,
       msg(hb_05()),
       0x141,
       false,
       8,
       {0x78, 0x56, 0x34, 0x12, 0x08, 0x01, 0x00, 0x81}},
      {"Heartbeat 0.6",
       v06,
       msg(hb_06()),
       0x141,
       false,
       8,
       {0x78, 0x56, 0x34, 0x12, 0x08, 0x02, 0x01, 0x00}},
      {"Estop 0.5", v05, msg(Estop{}), 0x142, false, 0, {}},
      {"Estop 0.6", v06, msg(Estop{}), 0x142, false, 0, {}},
      {"Get_Motor_Error 0.5",
       v05,
       msg(MotorError{0x0000000100000040ull}),
       0x143,
       false,
       8,
       {0x40, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00}},
      {"Get_Error 0.6",
       v06,
       msg(ErrorStatus{0x00000040, 0x00000001}),
       0x143,
       false,
       8,
       {0x40, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00}},
      {"Set_Axis_State 0.5", v05, msg(SetAxisState{8}), 0x147, false, 8, {0x08, 0, 0, 0}},
      {"Set_Axis_State 0.6", v06, msg(SetAxisState{8}), 0x147, false, 8, {0x08, 0, 0, 0}},
      {"Set_Axis_State IDLE", v05, msg(SetAxisState{1}), 0x147, false, 8, {0x01, 0, 0, 0}},
      {"Get_Encoder_Estimates",
       v05,
       msg(EncoderEstimates{1.5f, -2.0f}),
       0x149,
       false,
       8,
       {0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0}},
      {"Get_Encoder_Estimates 0.6",
       v06,
       msg(EncoderEstimates{1.5f, -2.0f}),
       0x149,
       false,
       8,
       {0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0}},
      {"Set_Controller_Mode",
       v05,
       msg(SetControllerMode{3, 3}),
       0x14B,
       false,
       8,
       {0x03, 0, 0, 0, 0x03, 0, 0, 0}},
      {"Set_Controller_Mode 0.6",
       v06,
       msg(SetControllerMode{2, 2}),
       0x14B,
       false,
       8,
       {0x02, 0, 0, 0, 0x02, 0, 0, 0}},
      {"Set_Input_Pos",
       v05,
       msg(SetInputPos{1.0f, 1234, -500}),
       0x14C,
       false,
       8,
       {0x00, 0x00, 0x80, 0x3F, 0xD2, 0x04, 0x0C, 0xFE}},
      {"Set_Input_Pos 0.6",
       v06,
       msg(SetInputPos{1.0f, 1234, -500}),
       0x14C,
       false,
       8,
       {0x00, 0x00, 0x80, 0x3F, 0xD2, 0x04, 0x0C, 0xFE}},
      {"Set_Input_Vel",
       v05,
       msg(SetInputVel{10.0f, 0.25f}),
       0x14D,
       false,
       8,
       {0x00, 0x00, 0x20, 0x41, 0x00, 0x00, 0x80, 0x3E}},
      {"Set_Input_Torque 0.5",
       v05,
       msg(SetInputTorque{0.5f}),
       0x14E,
       false,
       8,
       {0x00, 0x00, 0x00, 0x3F}},
      {"Set_Input_Torque 0.6",
       v06,
       msg(SetInputTorque{0.5f}),
       0x14E,
       false,
       8,
       {0x00, 0x00, 0x00, 0x3F}},
      {"Set_Limits",
       v05,
       msg(SetLimits{40.0f, 30.0f}),
       0x14F,
       false,
       8,
       {0x00, 0x00, 0x20, 0x42, 0x00, 0x00, 0xF0, 0x41}},
      {"Get_Iq",
       v05,
       msg(Iq{2.5f, -1.0f}),
       0x154,
       false,
       8,
       {0x00, 0x00, 0x20, 0x40, 0x00, 0x00, 0x80, 0xBF}},
      {"Reboot 0.5", v05, msg(Reboot{}), 0x156, false, 0, {}},
      {"Reboot 0.6", v06, msg(Reboot{1}), 0x156, false, 1, {0x01}},
      {"Get_Encoder_Count",
       v05,
       msg(EncoderCount{-2, 8190}),
       0x14A,
       false,
       8,
       {0xFE, 0xFF, 0xFF, 0xFF, 0xFE, 0x1F, 0x00, 0x00}},
      {"Get_Encoder_Error", v05, msg(EncoderError{0x10}), 0x144, false, 8, {0x10}},
      {"Get_Sensorless_Estimates",
       v05,
       msg(SensorlessEstimates{2.5f, -1.0f}),
       0x155,
       false,
       8,
       {0x00, 0x00, 0x20, 0x40, 0x00, 0x00, 0x80, 0xBF}},
      {"Get_Controller_Error", v05, msg(ControllerError{0x2}), 0x15D, false, 8, {0x02}},
      {"Get_Bus_Voltage_Current",
       v05,
       msg(BusVoltageCurrent{24.0f, 1.5f}),
       0x157,
       false,
       8,
       {0x00, 0x00, 0xC0, 0x41, 0x00, 0x00, 0xC0, 0x3F}},
      {"Clear_Errors 0.5", v05, msg(ClearErrors{}), 0x158, false, 0, {}},
      {"Clear_Errors 0.6", v06, msg(ClearErrors{1}), 0x158, false, 1, {0x01}},
      {"RTR Get_Encoder_Estimates",
       v05,
       msg(Request{cmd::get_encoder_estimates}),
       0x149,
       true,
       8,
       {}},
      {"RTR Get_Iq 0.6", v06, msg(Request{cmd::get_iq}), 0x154, true, 8, {}},
      {"unknown Set_Pos_Gain",
       v05,
       msg(Unknown{0x1A, false, 4, {0x00, 0x00, 0xA0, 0x41, 0, 0, 0, 0}}),
       0x15A,
       false,
       4,
       {0x00, 0x00, 0xA0, 0x41}},
  };
}

class CodecVectors : public ::testing::TestWithParam<Vector> {};

TEST_P(CodecVectors, EncodesToTheTableBytes) {
  const Vector& v = GetParam();
  const CanFrame f = encode(v.message, v.fw);
  EXPECT_EQ(f.id, v.id) << v.name;
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.rtr, v.rtr);
  EXPECT_EQ(f.dlc, v.dlc);
  EXPECT_EQ(f.data, v.data) << to_string(f);
  EXPECT_TRUE(f.valid());
}

TEST_P(CodecVectors, DecodesTheTableBytes) {
  const Vector& v = GetParam();
  CanFrame f;
  f.id = v.id;
  f.rtr = v.rtr;
  f.dlc = v.dlc;
  f.data = v.data;
  auto m = decode(f, v.fw);
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(*m, v.message) << v.name << ": " << describe(*m, v.fw);
}

INSTANTIATE_TEST_SUITE_P(Table, CodecVectors, ::testing::ValuesIn(vectors()),
                         [](const ::testing::TestParamInfo<Vector>& p) {
                           std::string n = p.param.name;
                           for (auto& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n + "_" + std::to_string(p.index);
                         });

TEST(CanSimple, IdIsNodeShiftedFiveOrCommand) {
  EXPECT_EQ(frame_id(0x01, 0x0C), 0x2Cu);  // the protocol document's own example
  EXPECT_EQ(frame_id(0x0A, cmd::heartbeat), 0x141u);
  EXPECT_EQ(frame_id(0x11, cmd::set_input_pos), 0x22Cu);
  EXPECT_EQ(frame_id(0x3F, 0x1F), 0x7FFu);
  EXPECT_EQ(node_of(0x22C), 0x11);
  EXPECT_EQ(cmd_of(0x22C), 0x0C);
}

TEST(CanSimple, TheSameGetErrorBytesReadAsEachFirmwareLayout) {
  CanFrame f = CanFrame::make(0x143, 8, {0x40, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00});
  auto old_fw = decode(f, Firmware::v0_5);
  auto new_fw = decode(f, Firmware::v0_6);
  ASSERT_TRUE(old_fw.ok() && new_fw.ok());
  EXPECT_EQ(std::get<MotorError>(old_fw->body).motor_error, 0x0000000100000040ull);
  EXPECT_EQ(std::get<ErrorStatus>(new_fw->body).active_errors, 0x40u);
  EXPECT_EQ(std::get<ErrorStatus>(new_fw->body).disarm_reason, 0x1u);
}

TEST(CanSimple, HeartbeatFlagsDependOnTheLayout) {
  // Bytes 5..7 = 01 01 81: 0.5.x reads motor/encoder/controller flags with trajectory done in
  // bit 7; 0.6 reads procedure_result 1 and trajectory_done from bit 0 of byte 6.
  CanFrame f = CanFrame::make(0x141, 8, {0, 0, 0, 0, 1, 0x01, 0x01, 0x81});
  auto a = std::get<Heartbeat>(decode(f, Firmware::v0_5)->body);
  EXPECT_EQ(a.axis_state, 1);
  EXPECT_EQ(a.motor_flags, 1);
  EXPECT_EQ(a.encoder_flags, 1);
  EXPECT_EQ(a.controller_flags, 1);
  EXPECT_TRUE(a.trajectory_done);
  auto b = std::get<Heartbeat>(decode(f, Firmware::v0_6)->body);
  EXPECT_EQ(b.procedure_result, 1);
  EXPECT_TRUE(b.trajectory_done);
  EXPECT_EQ(b.motor_flags, 0);
}

TEST(CanSimple, ShortHeartbeatStillCarriesErrorAndState) {
  CanFrame f = CanFrame::make(0x141, 5, {0x01, 0, 0, 0, 8});
  auto m = decode(f, Firmware::v0_5);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(std::get<Heartbeat>(m->body).axis_error, 1u);
  EXPECT_EQ(std::get<Heartbeat>(m->body).axis_state, 8);
}

TEST(CanSimple, TooShortFramesAreRefusedWithTheMessageName) {
  auto m = decode(CanFrame::make(0x14C, 4, {0, 0, 0x80, 0x3F}), Firmware::v0_5);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("Set_Input_Pos"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("0x0A"), std::string::npos);
  EXPECT_NE(m.error().message.find("needs 8 bytes, got 4"), std::string::npos);
  EXPECT_FALSE(decode(CanFrame::make(0x141, 3, {}), Firmware::v0_6).ok());
  EXPECT_FALSE(decode(CanFrame::make(0x147, 2, {}), Firmware::v0_5).ok());
}

TEST(CanSimple, ExtendedIdsAreNotCanSimple) {
  CanFrame f = CanFrame::make(0x00012345, 0, {});
  f.extended = true;
  auto m = decode(f, Firmware::v0_5);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("extended"), std::string::npos);
}

TEST(CanSimple, EmptyDataFrameOfAGetterIsARequest) {
  auto m = decode(CanFrame::make(0x149, 0, {}), Firmware::v0_5);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(std::get<Request>(m->body).cmd_id, cmd::get_encoder_estimates);
  // ... but an empty Estop is the command itself.
  EXPECT_TRUE(
      std::holds_alternative<Estop>(decode(CanFrame::make(0x142, 0), Firmware::v0_5)->body));
}

TEST(CanSimple, SetInputPosFeedForwardsRoundAndSaturate) {
  const auto p = SetInputPos::make(2.0, 1.2344, -0.0006);
  EXPECT_EQ(p.vel_ff_mrev_s, 1234);
  EXPECT_EQ(p.torque_ff_mnm, -1);
  EXPECT_EQ(SetInputPos::make(0, 100.0, 0).vel_ff_mrev_s, 32767);
  EXPECT_EQ(SetInputPos::make(0, -100.0, 0).vel_ff_mrev_s, -32767);
  EXPECT_EQ(SetInputPos::make(0, std::nan(""), 0).vel_ff_mrev_s, 0);
  EXPECT_NEAR(p.vel_ff_rev_s(), 1.234, 1e-12);
}

TEST(CanSimple, EveryMessageRoundTripsThroughItsFrame) {
  for (const Vector& v : vectors()) {
    auto back = decode(encode(v.message, v.fw), v.fw);
    ASSERT_TRUE(back.ok()) << v.name;
    EXPECT_EQ(*back, v.message) << v.name;
  }
}

TEST(CanSimple, NamesFollowTheFirmware) {
  EXPECT_EQ(name_of(cmd::get_error, Firmware::v0_5), "Get_Motor_Error");
  EXPECT_EQ(name_of(cmd::get_error, Firmware::v0_6), "Get_Error");
  EXPECT_EQ(name_of(cmd::set_input_pos, Firmware::v0_6), "Set_Input_Pos");
  EXPECT_EQ(axis_state_name(8), "CLOSED_LOOP_CONTROL");
  EXPECT_EQ(axis_state_name(42), "state 42");
  EXPECT_EQ(describe(Message{1, SetAxisState{1}}, Firmware::v0_5), "Set_Axis_State IDLE");
  EXPECT_EQ(describe(Message{1, SetInputPos{1.25f, 120, 0}}, Firmware::v0_5),
            "Set_Input_Pos pos=1.2500 rev vel_ff=0.120 rev/s torque_ff=0.000 N m");
  ASSERT_TRUE(parse_firmware("0.6").ok());
  EXPECT_EQ(*parse_firmware("0.6"), Firmware::v0_6);
  EXPECT_FALSE(parse_firmware("0.4").ok());
}

}  // namespace
}  // namespace wheg::hardware::cansimple
