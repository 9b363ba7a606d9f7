// Every frame wheg sends, as host (the codec, the backend) and as the boards (the emulator),
// held against our table of ODrive 0.5.6 CANSimple (cansimple_spec.hpp): id, DLC, direction,
// no stray bits, and each signal's value where the table puts it.

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <wheg/hardware/cansimple_spec.hpp>

#include "test_support.hpp"

namespace wheg::hardware::test {
namespace {

using namespace std::chrono_literals;
namespace spec = cs::spec;

// Records every frame sent through it.
class TapBus final : public CanBus {
 public:
  explicit TapBus(CanBus& inner) : inner_(inner) {}
  Status send(const CanFrame& f) override {
    {
      std::lock_guard lock(mutex_);
      sent_.push_back(f);
    }
    return inner_.send(f);
  }
  Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) override {
    return inner_.receive(timeout);
  }
  void close() noexcept override { inner_.close(); }
  std::optional<Error> error() const override { return inner_.error(); }
  std::string describe() const override { return "tap:" + inner_.describe(); }
  BusStats stats() const override { return inner_.stats(); }
  std::vector<CanFrame> sent() const {
    std::lock_guard lock(mutex_);
    return sent_;
  }

 private:
  CanBus& inner_;
  mutable std::mutex mutex_;
  std::vector<CanFrame> sent_;
};

void expect_all_conform(const std::vector<CanFrame>& frames, spec::Sender from,
                        std::set<std::string>* seen = nullptr) {
  int bad = 0;
  for (const auto& f : frames) {
    auto s = spec::check_frame(f, from);
    if (!s && ++bad <= 5) ADD_FAILURE() << s.error().describe();
    const auto* m = spec::find_0_5_6(static_cast<std::uint8_t>(f.id & 0x1F));
    if (seen != nullptr && m != nullptr) {
      seen->insert(std::string(m->name) + (f.rtr ? " (RTR)" : ""));
    }
  }
  EXPECT_EQ(bad, 0) << "of " << frames.size() << " frames";
}

double signal(const CanFrame& f, std::string_view name) {
  const auto* m = spec::find_0_5_6(static_cast<std::uint8_t>(f.id & 0x1F));
  if (m == nullptr) {
    ADD_FAILURE() << "no message for " << to_string(f);
    return NAN;
  }
  const auto* s = spec::find_signal(*m, name);
  if (s == nullptr) {
    ADD_FAILURE() << m->name << " has no signal " << name;
    return NAN;
  }
  return spec::value_of(*s, f);
}

TEST(CansimpleSpec, TableIsWellFormed) {
  std::set<std::uint8_t> ids;
  for (const auto& m : spec::messages_0_5_6()) {
    EXPECT_TRUE(ids.insert(m.cmd_id).second) << m.name;
    EXPECT_EQ(m.name, cs::name_of(m.cmd_id, cs::Firmware::v0_5));
    std::uint64_t covered = 0;
    for (const auto& s : m.signals) {
      ASSERT_LE(s.start_bit + s.bits, 8 * m.dlc) << m.name << " " << s.name;
      const std::uint64_t mask =
          (s.bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << s.bits) - 1) << s.start_bit;
      EXPECT_EQ(covered & mask, 0u) << m.name << " " << s.name << " overlaps";
      covered |= mask;
    }
  }
  EXPECT_EQ(ids.size(), 29u);
}

// Each typed message, encoded for 0.5.x with distinct values, puts them where the table says.
TEST(CansimpleSpec, CodecPutsEverySignalWhereTheTableSays) {
  const auto v05 = cs::Firmware::v0_5;
  auto enc = [&](cs::Body b) { return cs::encode({0x0C, std::move(b)}, v05); };
  auto conform = [](const CanFrame& f, spec::Sender from) {
    auto s = spec::check_frame(f, from);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  };
  using enum spec::Sender;

  auto f = enc(cs::SetAxisState{8});
  conform(f, host);
  EXPECT_EQ(signal(f, "Axis_Requested_State"), 8);
  f = enc(cs::SetControllerMode{3, 5});
  conform(f, host);
  EXPECT_EQ(signal(f, "Control_Mode"), 3);
  EXPECT_EQ(signal(f, "Input_Mode"), 5);
  f = enc(cs::SetInputPos::make(-1.25, 0.123, -0.456));
  conform(f, host);
  EXPECT_EQ(signal(f, "Input_Pos"), -1.25);
  EXPECT_NEAR(signal(f, "Vel_FF"), 0.123, 1e-9);
  EXPECT_NEAR(signal(f, "Torque_FF"), -0.456, 1e-9);
  f = enc(cs::SetInputVel{2.5f, -0.75f});
  conform(f, host);
  EXPECT_EQ(signal(f, "Input_Vel"), 2.5);
  EXPECT_EQ(signal(f, "Input_Torque_FF"), -0.75);
  f = enc(cs::SetInputTorque{0.375f});
  conform(f, host);
  EXPECT_EQ(signal(f, "Input_Torque"), 0.375);
  f = enc(cs::SetLimits{40.0f, 30.0f});
  conform(f, host);
  EXPECT_EQ(signal(f, "Velocity_Limit"), 40);
  EXPECT_EQ(signal(f, "Current_Limit"), 30);
  for (cs::Body b : {cs::Body{cs::Estop{}}, cs::Body{cs::Reboot{}}, cs::Body{cs::ClearErrors{}}}) {
    conform(enc(b), host);
  }
  for (const auto& m : spec::messages_0_5_6()) {
    if (m.readable) conform(enc(cs::Request{m.cmd_id}), host);
  }

  cs::Heartbeat hb;
  hb.axis_error = 0x800;
  hb.axis_state = 8;
  hb.motor_flags = 1;
  hb.encoder_flags = 1;
  hb.controller_flags = 1;
  hb.trajectory_done = true;
  f = enc(hb);
  conform(f, axis);
  EXPECT_EQ(signal(f, "Axis_Error"), 0x800);
  EXPECT_EQ(signal(f, "Axis_State"), 8);
  EXPECT_EQ(signal(f, "Motor_Error_Flag"), 1);
  EXPECT_EQ(signal(f, "Encoder_Error_Flag"), 1);
  EXPECT_EQ(signal(f, "Controller_Error_Flag"), 1);
  EXPECT_EQ(signal(f, "Trajectory_Done_Flag"), 1);
  f = enc(cs::MotorError{0x8});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Motor_Error"), 8);
  f = enc(cs::EncoderError{0x4});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Encoder_Error"), 4);
  f = enc(cs::SensorlessError{0x2});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Sensorless_Error"), 2);
  f = enc(cs::ControllerError{0x1});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Controller_Error"), 1);
  f = enc(cs::EncoderEstimates{1.5f, -2.25f});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Pos_Estimate"), 1.5);
  EXPECT_EQ(signal(f, "Vel_Estimate"), -2.25);
  f = enc(cs::EncoderCount{-12345, 6789});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Shadow_Count"), -12345);
  EXPECT_EQ(signal(f, "Count_in_CPR"), 6789);
  f = enc(cs::SensorlessEstimates{0.5f, 4.0f});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Sensorless_Pos_Estimate"), 0.5);
  EXPECT_EQ(signal(f, "Sensorless_Vel_Estimate"), 4.0);
  f = enc(cs::Iq{1.5f, 1.25f});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Iq_Setpoint"), 1.5);
  EXPECT_EQ(signal(f, "Iq_Measured"), 1.25);
  f = enc(cs::BusVoltageCurrent{24.0f, 0.5f});
  conform(f, axis);
  EXPECT_EQ(signal(f, "Bus_Voltage"), 24);
  EXPECT_EQ(signal(f, "Bus_Current"), 0.5);
}

// The backend's whole life (activate, a second of ticks with estimate requests, a fault,
// stop) against the emulator, and the emulator's answer to every read: every frame on the
// wire, both ways, conforms.
TEST(CansimpleSpec, EveryFrameOnTheWireConforms) {
  ManualClock clock{1s};
  MemoryBus bus("spec");
  auto host_end = bus.connect();
  auto device_end = bus.connect();
  TapBus host(*host_end);
  TapBus device(*device_end);
  OdriveEmulator emu(EmulatorConfig{}, clock.now());
  clock.set_hook([&](Nanoseconds t) { emu.step(device, t); });
  HardwareConfig hc;
  hc.request_estimates = true;
  HardwareBackend backend(default_robot(), host, clock, hc);
  RampController controller{0.5};
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(1).ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(loop.tick(DriveCommand{}).ok());
  for (const auto& m : spec::messages_0_5_6()) {
    if (!m.readable) continue;
    ASSERT_TRUE(host.send(cs::encode({0x0A, cs::Request{m.cmd_id}}, cs::Firmware::v0_5)).ok());
  }
  clock.sleep_until(clock.now() + 20ms);
  emu.raise_error(0x0C, cs::axis_error_0_5::motor_failed, clock.now());
  clock.sleep_until(clock.now() + 200ms);
  RobotState state;
  EXPECT_FALSE(backend.read(state).ok());  // the axis error: every axis to IDLE
  backend.stop();
  clock.sleep_until(clock.now() + 20ms);

  std::set<std::string> host_seen;
  std::set<std::string> axis_seen;
  expect_all_conform(host.sent(), spec::Sender::host, &host_seen);
  expect_all_conform(device.sent(), spec::Sender::axis, &axis_seen);
  for (const char* name : {"Clear_Errors", "Set_Controller_Mode", "Set_Limits", "Set_Input_Pos",
                           "Set_Axis_State", "Get_Encoder_Estimates (RTR)"}) {
    EXPECT_TRUE(host_seen.contains(name)) << name;
  }
  for (const char* name : {"Heartbeat", "Get_Encoder_Estimates", "Get_Iq",
                           "Get_Bus_Voltage_Current", "Get_Motor_Error"}) {
    EXPECT_TRUE(axis_seen.contains(name)) << name;
  }
}

}  // namespace
}  // namespace wheg::hardware::test
