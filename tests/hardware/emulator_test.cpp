// The ODrive emulator on its own: a test plays the host on an in-memory bus and moves
// time by hand.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/odrive_emulator.hpp>

namespace wheg::hardware {
namespace {

namespace cs = cansimple;
using namespace std::chrono_literals;

struct Bench {
  explicit Bench(EmulatorConfig c = {}) : emu(std::move(c), t) {
    auto [h, d] = MemoryBus::pair();
    host = std::move(h);
    device = std::move(d);
  }
  void send(std::uint8_t node, cs::Body body) {
    ASSERT_TRUE(host->send(cs::encode({node, std::move(body)}, emu.config().firmware)).ok());
  }
  void run_for(Nanoseconds dt) {
    const Nanoseconds end = t + dt;
    while (t < end) {
      t = std::min(end, t + 1ms);
      emu.step(*device, t);
    }
  }
  std::vector<cs::Message> received() {
    std::vector<cs::Message> out;
    for (;;) {
      auto r = host->receive(0ns);
      if (!r || !r->has_value()) break;
      auto m = cs::decode(**r, emu.config().firmware);
      EXPECT_TRUE(m.ok());
      if (m) out.push_back(*m);
    }
    return out;
  }
  template <typename T>
  std::vector<T> received_of(std::uint8_t node) {
    std::vector<T> out;
    for (const auto& m : received()) {
      if (m.node_id != node) continue;
      if (const auto* x = std::get_if<T>(&m.body)) out.push_back(*x);
    }
    return out;
  }

  Nanoseconds t{0};
  std::unique_ptr<CanBus> host;
  std::unique_ptr<CanBus> device;
  OdriveEmulator emu;
};

TEST(OdriveEmulator, SendsHeartbeatsEvery100msAndEstimatesEvery10ms) {
  Bench b;
  b.run_for(1s);
  std::map<std::uint8_t, int> hb;
  std::map<std::uint8_t, int> enc;
  for (const auto& m : b.received()) {
    if (std::holds_alternative<cs::Heartbeat>(m.body)) ++hb[m.node_id];
    if (std::holds_alternative<cs::EncoderEstimates>(m.body)) ++enc[m.node_id];
  }
  ASSERT_EQ(hb.size(), 8u);
  for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
    EXPECT_NEAR(hb[node], 10, 1) << int(node);
    EXPECT_NEAR(enc[node], 100, 1) << int(node);
  }
}

TEST(OdriveEmulator, ClosedLoopTracksSetInputPosThroughTheFilter) {
  Bench b;
  b.send(0x0A, cs::SetControllerMode{3, 3});
  b.send(0x0A, cs::SetAxisState{8});
  b.run_for(10ms);
  EXPECT_EQ(b.emu.axis(0x0A)->state, cs::axis_state::closed_loop_control);
  b.send(0x0A, cs::SetInputPos::make(1.0, 0.0, 0.0));
  b.run_for(50ms);
  const double early = b.emu.axis(0x0A)->pos_rev;
  EXPECT_GT(early, 0.05);  // moving, but filtered: not there yet
  EXPECT_LT(early, 0.9);
  b.run_for(500ms);
  EXPECT_NEAR(b.emu.axis(0x0A)->pos_rev, 1.0, 0.01);
  // and it reports it
  auto est = b.received_of<cs::EncoderEstimates>(0x0A);
  ASSERT_FALSE(est.empty());
  EXPECT_NEAR(est.back().pos_rev, 1.0, 0.01);
  // the other axes stayed put
  EXPECT_EQ(b.emu.axis(0x0B)->pos_rev, 0.0);
}

TEST(OdriveEmulator, VelocityLimitCapsTheMotor) {
  Bench b;
  b.send(0x0C, cs::SetControllerMode{3, 1});
  b.send(0x0C, cs::SetLimits{2.0f, 10.0f});
  b.send(0x0C, cs::SetAxisState{8});
  b.run_for(1ms);
  b.send(0x0C, cs::SetInputPos::make(100.0, 0.0, 0.0));
  b.run_for(1s);
  EXPECT_NEAR(b.emu.axis(0x0C)->pos_rev, 2.0, 0.01);
  EXPECT_LE(std::abs(b.emu.axis(0x0C)->vel_rev_s), 2.0);
}

TEST(OdriveEmulator, UncalibratedAxisRefusesClosedLoopUntilCalibrated) {
  EmulatorConfig c;
  c.calibrated = false;
  c.calibration_time_s = 0.5;
  Bench b(c);
  b.send(0x0D, cs::SetAxisState{8});
  b.run_for(10ms);
  EXPECT_EQ(b.emu.axis(0x0D)->state, cs::axis_state::idle);
  EXPECT_EQ(b.emu.axis(0x0D)->error, cs::axis_error_0_5::invalid_state);
  b.send(0x0D, cs::ClearErrors{});
  b.send(0x0D, cs::SetAxisState{3});
  b.run_for(100ms);
  EXPECT_EQ(b.emu.axis(0x0D)->state, cs::axis_state::full_calibration_sequence);
  b.run_for(500ms);
  EXPECT_EQ(b.emu.axis(0x0D)->state, cs::axis_state::idle);
  EXPECT_TRUE(b.emu.axis(0x0D)->calibrated);
  b.send(0x0D, cs::SetAxisState{8});
  b.run_for(1ms);
  EXPECT_EQ(b.emu.axis(0x0D)->state, cs::axis_state::closed_loop_control);
}

TEST(OdriveEmulator, AnswersRemoteReads) {
  Bench b;
  b.received();
  ASSERT_TRUE(
      b.host->send(CanFrame::remote(cs::frame_id(0x0B, cs::cmd::get_bus_voltage_current))).ok());
  ASSERT_TRUE(b.host->send(CanFrame::remote(cs::frame_id(0x0B, cs::cmd::get_iq))).ok());
  ASSERT_TRUE(b.host->send(CanFrame::remote(cs::frame_id(0x0B, cs::cmd::get_error))).ok());
  b.emu.step(*b.device, b.t);  // no time passes: only the replies
  auto msgs = b.received();
  ASSERT_EQ(msgs.size(), 3u);
  EXPECT_FLOAT_EQ(std::get<cs::BusVoltageCurrent>(msgs[0].body).voltage_v, 24.0f);
  EXPECT_TRUE(std::holds_alternative<cs::Iq>(msgs[1].body));
  EXPECT_TRUE(std::holds_alternative<cs::MotorError>(msgs[2].body));
  EXPECT_EQ(msgs[0].node_id, 0x0B);
}

TEST(OdriveEmulator, ErrorsDisarmAndClearErrorsClearsTheBoard) {
  Bench b;
  for (std::uint8_t n : {0x0E, 0x0F}) b.send(n, cs::SetAxisState{8});
  b.run_for(1ms);
  b.emu.raise_error(0x0E, cs::axis_error_0_5::motor_failed, b.t);
  b.send(0x0F, cs::Estop{});
  b.run_for(200ms);
  EXPECT_EQ(b.emu.axis(0x0E)->state, cs::axis_state::idle);
  EXPECT_EQ(b.emu.axis(0x0F)->error, cs::axis_error_0_5::estop_requested);
  auto hb = b.received_of<cs::Heartbeat>(0x0E);
  ASSERT_FALSE(hb.empty());
  EXPECT_EQ(hb.back().axis_error, cs::axis_error_0_5::motor_failed);
  EXPECT_EQ(hb.back().motor_flags, 1);
  ASSERT_TRUE(b.emu.axis(0x0E)->first_error_heartbeat.has_value());
  // A pending error keeps the axis out of closed loop.
  b.send(0x0E, cs::SetAxisState{8});
  b.run_for(1ms);
  EXPECT_EQ(b.emu.axis(0x0E)->state, cs::axis_state::idle);
  // 0.5.x clears the whole board: both axes of 0x0E/0x0F, and no other board.
  b.emu.raise_error(0x10, cs::axis_error_0_5::motor_failed, b.t);
  b.send(0x0E, cs::ClearErrors{});
  b.run_for(1ms);
  EXPECT_EQ(b.emu.axis(0x0E)->error, 0u);
  EXPECT_EQ(b.emu.axis(0x0F)->error, 0u);
  EXPECT_EQ(b.emu.axis(0x10)->error, cs::axis_error_0_5::motor_failed);
}

TEST(OdriveEmulator, WatchdogIdlesAnAxisNobodyTalksTo) {
  EmulatorConfig c;
  c.watchdog_timeout_s = 0.2;
  Bench b(c);
  b.send(0x10, cs::SetAxisState{8});
  b.run_for(150ms);
  b.send(0x10, cs::SetInputPos::make(0, 0, 0));  // feeds it
  b.run_for(150ms);
  EXPECT_EQ(b.emu.axis(0x10)->state, cs::axis_state::closed_loop_control);
  b.run_for(100ms);
  EXPECT_EQ(b.emu.axis(0x10)->state, cs::axis_state::idle);
  EXPECT_EQ(b.emu.axis(0x10)->error, cs::axis_error_0_5::watchdog_timer_expired);
}

TEST(OdriveEmulator, FaultInjectionDropsAndSilences) {
  Bench b;
  b.emu.drop_heartbeats(0x0C);
  b.emu.drop_estimates(0x0D);
  b.run_for(300ms);
  auto msgs = b.received();
  int hb_0c = 0;
  int enc_0d = 0;
  int hb_0d = 0;
  for (const auto& m : msgs) {
    hb_0c += m.node_id == 0x0C && std::holds_alternative<cs::Heartbeat>(m.body);
    enc_0d += m.node_id == 0x0D && std::holds_alternative<cs::EncoderEstimates>(m.body);
    hb_0d += m.node_id == 0x0D && std::holds_alternative<cs::Heartbeat>(m.body);
  }
  EXPECT_EQ(hb_0c, 0);
  EXPECT_EQ(enc_0d, 0);
  EXPECT_GT(hb_0d, 0);
  b.emu.set_silent(true);
  b.run_for(300ms);
  EXPECT_TRUE(b.received().empty());
  // Silent, but still obeys.
  b.send(0x0A, cs::SetAxisState{8});
  b.run_for(1ms);
  EXPECT_EQ(b.emu.axis(0x0A)->state, cs::axis_state::closed_loop_control);
}

TEST(OdriveEmulator, SpeaksTheFirmware06Layout) {
  EmulatorConfig c;
  c.firmware = cs::Firmware::v0_6;
  Bench b(c);
  b.run_for(150ms);
  auto hb = b.received_of<cs::Heartbeat>(0x0A);
  ASSERT_FALSE(hb.empty());
  EXPECT_TRUE(hb.back().trajectory_done);
  ASSERT_TRUE(b.host->send(CanFrame::remote(cs::frame_id(0x0A, cs::cmd::get_error))).ok());
  b.emu.step(*b.device, b.t);
  auto err = b.received_of<cs::ErrorStatus>(0x0A);
  ASSERT_EQ(err.size(), 1u);
}

TEST(OdriveEmulator, LogsCommandsInArrivalOrderAndIgnoresOtherNodes) {
  Bench b;
  b.send(0x0A, cs::ClearErrors{});
  b.send(0x20, cs::SetAxisState{8});  // not one of ours
  b.send(0x0A, cs::SetAxisState{8});
  b.run_for(1ms);
  ASSERT_EQ(b.emu.log().size(), 2u);
  EXPECT_TRUE(std::holds_alternative<cs::ClearErrors>(b.emu.log()[0].message.body));
  EXPECT_TRUE(std::holds_alternative<cs::SetAxisState>(b.emu.log()[1].message.body));
}

TEST(OdriveEmulator, RebootForgetsPositionAndErrors) {
  Bench b;
  b.send(0x0A, cs::SetAxisState{8});
  b.run_for(1ms);
  b.send(0x0A, cs::SetInputPos::make(0.5, 0, 0));
  b.run_for(300ms);
  b.emu.raise_error(0x0B, 0x40, b.t);
  b.send(0x0A, cs::Reboot{});
  b.run_for(1ms);
  EXPECT_EQ(b.emu.axis(0x0A)->state, cs::axis_state::idle);
  EXPECT_NEAR(b.emu.axis(0x0A)->pos_rev, 0.0, 1e-3);
  EXPECT_EQ(b.emu.axis(0x0B)->error, 0u);
}

}  // namespace
}  // namespace wheg::hardware
