// The ODrive emulator as a client on the wire sees it: SLCAN over a real pseudo-terminal,
// the emulator in its own thread on the real clock. Every read of firmware 0.5.6 gets a
// plausible answer; garbled lines are answered with BEL and never make it deaf; non-finite
// inputs are ignored and counted.

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include <wheg/hardware/cansimple_spec.hpp>

#include "test_support.hpp"

namespace wheg::hardware::test {
namespace {

using namespace std::chrono_literals;

// The emulator and a host bus on a pty (test_support.hpp), with helpers to talk to it.
struct Wire : test::EmulatorOnPty {
  explicit Wire(EmulatorConfig ec = {}) : EmulatorOnPty(std::move(ec)) {}

  void send(std::uint8_t node, cs::Body body) {
    ASSERT_TRUE(host->send(cs::encode({node, std::move(body)}, cs::Firmware::v0_5)).ok());
  }
  // Sends an RTR and waits for the data frame with the same id.
  std::optional<CanFrame> read(std::uint8_t node, std::uint8_t cmd_id) {
    const std::uint32_t id = cs::frame_id(node, cmd_id);
    EXPECT_TRUE(host->send(cs::encode({node, cs::Request{cmd_id}}, cs::Firmware::v0_5)).ok());
    const auto deadline = clock.now() + Nanoseconds(500ms);
    while (clock.now() < deadline) {
      auto r = host->receive(Nanoseconds(20ms));
      if (!r) {
        ADD_FAILURE() << r.error().describe();
        return std::nullopt;
      }
      if (r->has_value() && (*r)->id == id && !(*r)->rtr) return **r;
    }
    return std::nullopt;
  }
  template <typename T>
  std::optional<T> read_as(std::uint8_t node, std::uint8_t cmd_id) {
    auto f = read(node, cmd_id);
    if (!f) return std::nullopt;
    EXPECT_TRUE(cs::spec::check_frame(*f, cs::spec::Sender::axis).ok()) << to_string(*f);
    auto m = cs::decode(*f, cs::Firmware::v0_5);
    if (!m || !std::holds_alternative<T>(m->body)) return std::nullopt;
    return std::get<T>(m->body);
  }
  // Drains what arrived, so that the host's receive side keeps up.
  void drain_for(Nanoseconds d) {
    const auto end = clock.now() + d;
    while (clock.now() < end) (void)host->receive(Nanoseconds(5ms));
  }
  EmulatedAxis axis(std::uint8_t node) {
    return runner->with([&](OdriveEmulator& e) { return *e.axis(node); });
  }
};

TEST(EmulatorWire, AnswersEveryReadOfFirmware056) {
  Wire w;
  w.send(0x0A, cs::SetAxisState{cs::axis_state::closed_loop_control});
  w.send(0x0A, cs::SetInputPos::make(0.75, 0.0, 0.3));  // 0.3 N m feed-forward
  w.drain_for(300ms);

  const auto count = w.read_as<cs::EncoderCount>(0x0A, cs::cmd::get_encoder_count);
  ASSERT_TRUE(count.has_value()) << "no Get_Encoder_Count reply";
  EXPECT_NEAR(count->shadow_count, 0.75 * 8192, 20);
  EXPECT_EQ(count->count_in_cpr, ((count->shadow_count % 8192) + 8192) % 8192);

  const auto est = w.read_as<cs::EncoderEstimates>(0x0A, cs::cmd::get_encoder_estimates);
  const auto sless = w.read_as<cs::SensorlessEstimates>(0x0A, cs::cmd::get_sensorless_estimates);
  ASSERT_TRUE(est.has_value());
  ASSERT_TRUE(sless.has_value()) << "no Get_Sensorless_Estimates reply";
  EXPECT_NEAR(sless->pos_rev, est->pos_rev, 1e-3);
  EXPECT_NEAR(sless->pos_rev, 0.75, 1e-2);

  const auto iq = w.read_as<cs::Iq>(0x0A, cs::cmd::get_iq);
  ASSERT_TRUE(iq.has_value());
  EXPECT_NEAR(iq->setpoint_a, 0.3 / 0.03, 0.2);  // torque / torque constant
  EXPECT_NEAR(iq->measured_a, iq->setpoint_a, 0.2);

  const auto bus = w.read_as<cs::BusVoltageCurrent>(0x0A, cs::cmd::get_bus_voltage_current);
  ASSERT_TRUE(bus.has_value());
  EXPECT_FLOAT_EQ(bus->voltage_v, 24.0f);
  EXPECT_GT(bus->current_a, 0.0f);
  EXPECT_LT(bus->current_a, 5.0f);

  for (std::uint8_t c : {cs::cmd::get_encoder_error, cs::cmd::get_sensorless_error,
                         cs::cmd::get_controller_error, cs::cmd::get_error}) {
    auto f = w.read(0x0A, c);
    ASSERT_TRUE(f.has_value()) << "no reply to " << cs::name_of(c, cs::Firmware::v0_5);
    EXPECT_TRUE(cs::spec::check_frame(*f, cs::spec::Sender::axis).ok()) << to_string(*f);
    EXPECT_EQ(f->data, (std::array<std::uint8_t, 8>{})) << cs::name_of(c, cs::Firmware::v0_5);
  }
  // Every read the table lists is answered.
  for (const auto& m : cs::spec::messages_0_5_6()) {
    if (!m.readable) continue;
    EXPECT_TRUE(w.read(0x0B, m.cmd_id).has_value()) << m.name;
  }
}

TEST(EmulatorWire, IgnoresNonFiniteInputsAndItsEstimatesStayFinite) {
  Wire w;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  w.send(0x0C, cs::SetAxisState{cs::axis_state::closed_loop_control});
  w.send(0x0C, cs::SetInputPos::make(0.25, 0.0, 0.0));
  w.drain_for(200ms);
  w.send(0x0C, cs::SetInputPos{kNaN, 0, 0});
  w.send(0x0C, cs::SetInputPos{kInf, 0, 0});
  w.send(0x0C, cs::SetControllerMode{cs::control_mode::velocity, cs::input_mode::passthrough});
  w.send(0x0C, cs::SetInputVel{kNaN, 0.0f});
  w.send(0x0C, cs::SetControllerMode{cs::control_mode::torque, cs::input_mode::passthrough});
  w.send(0x0C, cs::SetInputTorque{kNaN});
  w.send(0x0C, cs::SetControllerMode{cs::control_mode::position, cs::input_mode::passthrough});
  w.drain_for(200ms);

  const auto est = w.read_as<cs::EncoderEstimates>(0x0C, cs::cmd::get_encoder_estimates);
  ASSERT_TRUE(est.has_value());
  EXPECT_TRUE(std::isfinite(est->pos_rev) && std::isfinite(est->vel_rev_s));
  EXPECT_NEAR(est->pos_rev, 0.25, 1e-2) << "holds the last finite setpoint";
  const auto iq = w.read_as<cs::Iq>(0x0C, cs::cmd::get_iq);
  ASSERT_TRUE(iq.has_value());
  EXPECT_TRUE(std::isfinite(iq->setpoint_a));
  const EmulatedAxis a = w.axis(0x0C);
  EXPECT_EQ(a.state, cs::axis_state::closed_loop_control);
  EXPECT_EQ(a.non_finite_inputs, 4u);
  EXPECT_TRUE(std::isfinite(a.input_pos_rev) && std::isfinite(a.input_vel_rev_s) &&
              std::isfinite(a.input_torque_nm));
  EXPECT_EQ(w.runner->with([](OdriveEmulator& e) { return e.non_finite_inputs(); }), 4u);

  // And after Clear_Errors and IDLE, still finite.
  w.send(0x0C, cs::ClearErrors{});
  w.send(0x0C, cs::SetAxisState{cs::axis_state::idle});
  w.drain_for(100ms);
  const auto after = w.read_as<cs::EncoderEstimates>(0x0C, cs::cmd::get_encoder_estimates);
  ASSERT_TRUE(after.has_value());
  EXPECT_TRUE(std::isfinite(after->pos_rev) && std::isfinite(after->vel_rev_s));
}

// The emulator on a pty's master end, the test writing and reading raw bytes on the slave
// end: what a client sends, byte for byte.
struct RawWire {
  RawWire() : emu(EmulatorConfig{}, clock.now()) {
    auto pty = open_pty_pair();
    if (!pty) throw std::runtime_error(pty.error().describe());
    SlcanOptions ao;
    ao.role = SlcanRole::adapter;
    auto a = SlcanBus::adopt(pty->master_fd, "emulator", ao);
    if (!a) throw std::runtime_error(a.error().describe());
    adapter = std::move(a).value();
    fd = pty->slave_fd;
    runner = std::make_unique<EmulatorRunner>(emu, *adapter, clock);
  }
  ~RawWire() {
    runner->stop();
    ::close(fd);
  }
  void write(std::string_view bytes) {
    ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  // Reads for `d`, returning everything that arrived.
  std::string read_for(Nanoseconds d) {
    std::string got;
    const auto end = clock.now() + d;
    while (clock.now() < end) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 5) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
  EmulatedAxis axis(std::uint8_t node) {
    return runner->with([&](OdriveEmulator& e) { return *e.axis(node); });
  }

  SteadyClock clock;
  OdriveEmulator emu;
  std::unique_ptr<SlcanBus> adapter;
  std::unique_ptr<EmulatorRunner> runner;
  int fd = -1;
};

std::string slcan_line(std::uint8_t node, cs::Body body) {
  return slcan::encode(cs::encode({node, std::move(body)}, cs::Firmware::v0_5));
}

TEST(EmulatorWire, AnswersBadLinesWithBelAndStillObeys) {
  RawWire w;
  w.write("O\r");
  w.write(slcan_line(0x0A, cs::SetAxisState{cs::axis_state::closed_loop_control}));
  (void)w.read_for(50ms);
  ASSERT_EQ(w.axis(0x0A).state, cs::axis_state::closed_loop_control);

  // 20 malformed lines of every kind: short, bad hex, too long, control bytes, unknown.
  const std::string bad[] = {"t1",
                             "t14G8",
                             "t14A9000000000000000000",
                             "T1234",
                             std::string(60, 'x'),
                             "t14\x01"
                             "8",
                             "\x80\x81",
                             "#$%",
                             "r14",
                             "t147800"};
  std::string burst;
  for (int i = 0; i < 20; ++i) burst += bad[i % std::size(bad)] + "\r";
  w.write(burst);
  const std::string reply = w.read_for(100ms);
  EXPECT_GE(std::count(reply.begin(), reply.end(), '\a'), 20) << "a BEL for every bad line";

  w.write(slcan_line(0x0A, cs::SetAxisState{cs::axis_state::idle}));
  (void)w.read_for(50ms);
  EXPECT_EQ(w.axis(0x0A).state, cs::axis_state::idle) << "deaf after garbage";
  EXPECT_FALSE(w.adapter->error().has_value());
  const BusStats st = w.adapter->stats();
  EXPECT_GE(st.bad_input, 20u);
  EXPECT_GE(st.bad_lines_last_100, 18u);  // the rate: most of the last lines were bad
  EXPECT_LE(st.bad_lines_last_100, 100u);
}

}  // namespace
}  // namespace wheg::hardware::test
