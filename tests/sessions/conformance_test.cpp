// Every session, simulated or real, behaves the same where Session says it does, and as its
// policy says where they differ (session_runner.hpp). The same cases run against the
// simulation and against the robot's backend driving the ODrive emulator over a real SLCAN
// pseudo-terminal.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <wheg/core/session_runner.hpp>
#include <wheg/engine/sim_session.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_session.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/hardware/slcan.hpp>
#include <wheg/robot/robot_description.hpp>

#include "../core/session_test_support.hpp"

namespace wheg {
namespace {

using namespace std::chrono_literals;
using test::action;
using test::eventually;
using test::has_event;
using test::ramp_catalog;

RobotDescription robot() {
  auto r = default_robot_description();
  EXPECT_TRUE(r.ok());
  return *r;
}

std::filesystem::path data_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("wheg-conformance-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A running session and whatever it runs on.
struct Rig {
  virtual ~Rig() = default;
  std::unique_ptr<SessionRunner> session;
  bool real = false;
};

struct SimRig final : Rig {
  SimRig() {
    engine::SimSessionConfig config;
    config.robot = robot();
    config.scene.name = "flat";
    config.asset_dir = WHEG_ASSET_DIR;
    config.session.data_dir = data_dir("sim");
    config.session.controller = "ramp";
    config.fidelity = engine::Fidelity::reduced;
    config.session.initial_command.h_m = 0.10;
    auto s = engine::make_sim_session(std::move(config), ramp_catalog());
    if (!s) throw std::runtime_error(s.error().describe());
    session = std::move(s).value();
  }
  ~SimRig() override { session.reset(); }
};

struct RobotRig final : Rig {
  RobotRig() : emu({}, clock.now()) {
    real = true;
    auto pty = hardware::open_pty_pair();
    if (!pty) throw std::runtime_error(pty.error().describe());
    hardware::SlcanOptions adapter_options;
    adapter_options.role = hardware::SlcanRole::adapter;
    auto a = hardware::SlcanBus::adopt(pty->master_fd, "emulator", adapter_options);
    if (!a) throw std::runtime_error(a.error().describe());
    adapter = std::move(a).value();
    emulator = std::make_unique<hardware::EmulatorRunner>(emu, *adapter, clock);
    auto h = hardware::SlcanBus::adopt(pty->slave_fd, pty->slave_path, hardware::SlcanOptions{});
    if (!h) throw std::runtime_error(h.error().describe());
    host = std::move(h).value();
    hardware::HardwareSessionConfig config;
    config.robot = robot();
    config.bus_name = host->describe();
    config.session.data_dir = data_dir("robot");
    config.session.controller = "ramp";
    config.session.initial_command.h_m = 0.10;
    auto s = hardware::make_hardware_session(std::move(config), ramp_catalog(), *host, clock);
    if (!s) throw std::runtime_error(s.error().describe());
    session = std::move(s).value();
  }
  ~RobotRig() override {
    session.reset();  // idles the axes while the emulator still listens
    if (emulator) emulator->stop();
  }
  hardware::SteadyClock clock;
  hardware::OdriveEmulator emu;
  std::unique_ptr<hardware::SlcanBus> adapter;
  std::unique_ptr<hardware::EmulatorRunner> emulator;
  std::unique_ptr<hardware::SlcanBus> host;
};

double state_value(const Snapshot& snap, std::size_t i) {
  return snap.controller_state_values.at(i);
}

DriveRequest moving(double v, double deadman_s = 5.0) {
  DriveRequest r;
  r.command.v_m_s = v;
  r.command.h_m = 0.10;
  r.command.mode = WheelMode::legged;
  r.deadman_s = deadman_s;
  r.received = std::chrono::steady_clock::now();
  return r;
}

class SessionConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "sim") {
      rig_ = std::make_unique<SimRig>();
    } else {
      rig_ = std::make_unique<RobotRig>();
    }
    ASSERT_TRUE(session().start()) << session().status().fault;
    ASSERT_TRUE(eventually([&] { return session().latest()->seq > 5; }));
  }
  SessionRunner& session() { return *rig_->session; }
  bool real() const { return rig_->real; }
  std::unique_ptr<Rig> rig_;
};

TEST_P(SessionConformance, TicksAndReportsItself) {
  const auto first = session().latest()->seq;
  ASSERT_TRUE(eventually([&] { return session().latest()->seq >= first + 10; }));
  const SessionStatus status = session().status();
  EXPECT_EQ(status.robot, robot().name);
  EXPECT_EQ(status.controller, "ramp");
  EXPECT_FALSE(status.faulted) << status.fault;
  EXPECT_DOUBLE_EQ(status.period_s, 0.02);
  EXPECT_FALSE(session().latest()->parts.empty());
  EXPECT_EQ(session().simulation() != nullptr, !real());
}

TEST_P(SessionConformance, ControllerSwitchKeepsTickNumberAndCommand) {
  ASSERT_TRUE(session().drive(moving(0.05)));
  ASSERT_TRUE(eventually([&] { return session().latest()->command.v_m_s == 0.05; }));
  const auto before = session().latest()->seq;
  ControllerChange change;
  change.name = "ramp_v1";
  auto list = session().change_controller(change);
  ASSERT_TRUE(list) << list.error().describe();
  EXPECT_EQ(list->current, "ramp_v1");
  const auto after = session().latest();
  EXPECT_GE(after->seq, before) << "the tick number dropped back on a controller switch";
  EXPECT_EQ(after->command.v_m_s, 0.05) << "the last command reverted on a controller switch";
  EXPECT_EQ(after->controller, "ramp_v1");
  EXPECT_TRUE(has_event(session(), "controller_changed"));
}

TEST_P(SessionConformance, ParameterChangeKeepsTheRunningControllersState) {
  ASSERT_TRUE(eventually([&] { return state_value(*session().latest(), 0) > 0.2; }));
  ControllerChange change;
  change.params = {{"rate_rad_s", 1.5}};
  auto list = session().change_controller(change);
  ASSERT_TRUE(list) << list.error().describe();
  EXPECT_EQ(list->values.at(0).value, 1.5);
  const auto snap = session().latest();
  EXPECT_GT(state_value(*snap, 0), 0.2) << "set_params reset the controller";
  ASSERT_TRUE(eventually([&] { return state_value(*session().latest(), 1) == 1.5; }));
  EXPECT_TRUE(has_event(session(), "params_changed"));
}

TEST_P(SessionConformance, ParameterChangeWithoutLiveParamsMakesANewController) {
  ControllerChange to_v1;
  to_v1.name = "ramp_v1";
  ASSERT_TRUE(session().change_controller(to_v1));
  ASSERT_TRUE(eventually([&] { return state_value(*session().latest(), 0) > 0.2; }));
  ControllerChange change;
  change.params = {{"rate_rad_s", 1.0}};
  ASSERT_TRUE(session().change_controller(change));
  EXPECT_LT(state_value(*session().latest(), 0), 0.2) << "expected a fresh controller";
  EXPECT_EQ(session().controllers().values.at(0).value, 1.0);
}

TEST_P(SessionConformance, RefusesUnknownControllersAndOutOfRangeParameters) {
  ControllerChange unknown;
  unknown.name = "nope";
  auto a = session().change_controller(unknown);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, "unknown_name");
  EXPECT_EQ(a.error().field, "name");
  ControllerChange high;
  high.params = {{"rate_rad_s", 9.0}};
  auto b = session().change_controller(high);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, "out_of_range");
  EXPECT_EQ(b.error().field, "params.rate_rad_s");
  EXPECT_NE(b.error().message.find("[0, 2] rad/s"), std::string::npos) << b.error().message;
  ControllerChange stray;
  stray.params = {{"gain", 1.0}};
  auto c = session().change_controller(stray);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, "unknown_name");
  EXPECT_EQ(session().controllers().values.at(0).value, 0.5) << "a refused change changed";
}

TEST_P(SessionConformance, StopMotionStopsAtOnceAndKeepsHeight) {
  ASSERT_TRUE(session().drive(moving(0.05)));
  ASSERT_TRUE(eventually([&] { return session().latest()->command.v_m_s == 0.05; }));
  session().stop_motion();
  ASSERT_TRUE(eventually([&] { return session().latest()->command.v_m_s == 0.0; }, 500ms));
  EXPECT_EQ(session().latest()->command.h_m, 0.10);
  EXPECT_EQ(session().latest()->command.mode, WheelMode::legged);
}

TEST_P(SessionConformance, DeadmanStopsAsThePolicySays) {
  ASSERT_TRUE(session().drive(moving(0.05, 0.1)));
  ASSERT_TRUE(eventually([&] { return has_event(session(), "deadman"); }));
  EXPECT_TRUE(eventually([&] { return session().latest()->deadman_stopped || real(); }));
  // The robot: a silent operator is a fault until `sim reset`; the simulation just stops.
  EXPECT_EQ(eventually([&] { return session().status().faulted; }, 500ms), real());
}

TEST_P(SessionConformance, PauseAsThePolicySaysAndResetRecovers) {
  auto paused = session().sim(action(SimActionKind::pause));
  ASSERT_TRUE(paused);
  if (real()) {
    // The emergency stop: latched until reset, resume refused.
    ASSERT_TRUE(eventually([&] { return session().status().faulted; }));
    auto resumed = session().sim(action(SimActionKind::resume));
    ASSERT_FALSE(resumed);
    EXPECT_EQ(resumed.error().code, "faulted");
    EXPECT_TRUE(has_event(session(), "emergency_stop"));
    ControllerChange change;
    change.name = "ramp_v1";
    EXPECT_FALSE(session().change_controller(change)) << "switched while faulted";
  } else {
    // Time stands still.
    const double t = session().status().t_s;
    std::this_thread::sleep_for(150ms);
    EXPECT_EQ(session().status().t_s, t);
    EXPECT_TRUE(has_event(session(), "paused"));
    auto stepped = session().sim(action(SimActionKind::step, 3));
    ASSERT_TRUE(stepped);
    EXPECT_NEAR(stepped->t_s - t, 0.06, 1e-9);
  }
  const auto seq_before = session().latest()->seq;
  auto reset = session().sim(action(SimActionKind::reset));
  ASSERT_TRUE(reset) << reset.error().describe();
  EXPECT_FALSE(session().status().faulted) << session().status().fault;
  EXPECT_GE(session().latest()->seq, seq_before) << "the tick number dropped back on reset";
  EXPECT_TRUE(has_event(session(), "reset"));
  if (!real()) {
    ASSERT_TRUE(session().sim(action(SimActionKind::resume)));
  }
  const auto seq = session().latest()->seq;
  EXPECT_TRUE(eventually([&] { return session().latest()->seq > seq + 5; }));
}

TEST_P(SessionConformance, StepAndRateOnlyWhereTimeIsSimulated) {
  auto step = session().sim(action(SimActionKind::step, 1));
  auto rate = session().sim(action(SimActionKind::rate, 1, 2.0));
  EXPECT_EQ(step.ok(), !real());
  EXPECT_EQ(rate.ok(), !real());
  if (real()) {
    EXPECT_EQ(step.error().code, "unsupported");
    EXPECT_EQ(rate.error().field, "rate");
  }
}

TEST_P(SessionConformance, RecordsTicksToCsv) {
  RecordRequest start;
  start.file = "conformance.csv";
  auto on = session().record(start);
  ASSERT_TRUE(on) << on.error().describe();
  EXPECT_TRUE(on->recording);
  std::this_thread::sleep_for(200ms);
  RecordRequest stop;
  stop.start = false;
  auto off = session().record(stop);
  ASSERT_TRUE(off) << off.error().describe();
  EXPECT_GT(off->rows, 3u);
  EXPECT_TRUE(has_event(session(), "record_started"));
  EXPECT_TRUE(has_event(session(), "record_stopped"));
}

INSTANTIATE_TEST_SUITE_P(Both, SessionConformance, ::testing::Values("sim", "robot"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace wheg
