// HardwareBackend against the ODrive emulator over the in-memory bus, in one thread with a
// ManualClock: the activation sequence, the 50 Hz target stream and its gearing, the state
// read back, and each safety event one by one (IDLE on every axis within 100 ms, and the
// reason). Deterministic: time moves only when the backend sleeps.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

#include <wheg/robot/gearing.hpp>

#include "test_support.hpp"

namespace wheg::hardware::test {
namespace {

using namespace std::chrono_literals;

constexpr Nanoseconds kSafetyBound = 100ms;

// Ticks until the loop faults; returns the number of good ticks.
int run_until_fault(ControlLoop& loop, int max_ticks) {
  for (int i = 0; i < max_ticks; ++i) {
    if (!loop.tick(DriveCommand{})) return i;
  }
  return max_ticks;
}

struct Started {
  explicit Started(EmulatorConfig ec = {}, HardwareConfig hc = {})
      : rig(std::move(ec), hc), loop(rig.backend, controller, 0.02) {
    auto s = loop.start(1);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  }
  MemRig rig;
  RampController controller{0.5};
  ControlLoop loop;
};

// The longest time between two frames to an axis while it is armed: from its entering
// closed loop to its next IDLE command (or the end of the log).
Nanoseconds longest_armed_gap(const OdriveEmulator& emu, std::uint8_t node) {
  Nanoseconds longest{0};
  std::optional<Nanoseconds> last;
  for (const auto& c : commands_of(emu, node)) {
    const auto* s = std::get_if<cs::SetAxisState>(&c.message.body);
    if (last) {
      longest = std::max(longest, c.t - *last);
      last = c.t;
    }
    if (s && s->requested_state == cs::axis_state::closed_loop_control) last = c.t;
    if (s && s->requested_state == cs::axis_state::idle) last.reset();
  }
  return longest;
}

TEST(HardwareBackend, ARefusedActivationIdlesEveryAxisAtOnceAndStarvesNone) {
  MemRig rig;
  rig.emu.set_calibrated(0x0D, false);  // answers closed loop with IDLE, INVALID_STATE
  const Nanoseconds start = rig.clock.now();
  auto s = rig.backend.activate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("0x0D"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("refused"), std::string::npos) << s.error().message;
  const Nanoseconds took = rig.clock.now() - start;
  EXPECT_LT(took, 400ms) << "waited out the timeout: " << ns_to_seconds(took) << " s";
  // In 1 ms steps: the emulator stamps a frame with the time of the step that takes it.
  for (int i = 0; i < 20; ++i) rig.clock.advance(1ms);
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::idle));
  Nanoseconds longest{0};
  for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
    longest = std::max(longest, longest_armed_gap(rig.emu, node));
    EXPECT_LE(longest_armed_gap(rig.emu, node), kSafetyBound)
        << "axis " << int(node) << " armed without a frame for "
        << ns_to_seconds(longest_armed_gap(rig.emu, node)) << " s";
  }
  // The measured times, for the record (--gtest_output=xml).
  RecordProperty("activation_to_refusal_ms", std::to_string(ns_to_seconds(took) * 1e3));
  RecordProperty("longest_armed_gap_ms", std::to_string(ns_to_seconds(longest) * 1e3));
}

// A slow axis (its closed-loop heartbeat late) must not starve the ones already armed.
TEST(HardwareBackend, ActivationFeedsArmedAxesWhileItWaits) {
  MemRig rig;
  // Once asked for closed loop, 0x0E confirms it about 0.5 s late.
  bool delayed = false;
  rig.clock.set_hook([&](Nanoseconds t) {
    rig.emu.step(*rig.device, t);
    if (delayed || only<cs::SetAxisState>(commands_of(rig.emu, 0x0E)).empty()) return;
    rig.emu.drop_next_heartbeats(0x0E, 5);
    delayed = true;
  });
  const Nanoseconds start = rig.clock.now();
  auto s = rig.backend.activate();
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_TRUE(delayed);
  EXPECT_GT(rig.clock.now() - start, 500ms) << "the slow axis did delay activation";
  for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
    EXPECT_LE(longest_armed_gap(rig.emu, node), kSafetyBound) << "axis " << int(node);
  }
}

TEST(HardwareBackend, ActivatesEveryAxisInTheDocumentedOrder) {
  MemRig rig;
  ASSERT_TRUE(rig.backend.configure().ok());
  auto s = rig.backend.activate();
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_EQ(rig.backend.phase(), HardwareBackend::Phase::active);
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::closed_loop_control));

  for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
    const auto cmds = commands_of(rig.emu, node);
    ASSERT_GE(cmds.size(), 5u) << int(node);
    EXPECT_TRUE(std::holds_alternative<cs::ClearErrors>(cmds[0].message.body)) << int(node);
    const auto& mode = std::get<cs::SetControllerMode>(cmds[1].message.body);
    EXPECT_EQ(mode.control_mode, cs::control_mode::position);
    EXPECT_EQ(mode.input_mode, cs::input_mode::pos_filter);
    const auto& limits = std::get<cs::SetLimits>(cmds[2].message.body);
    EXPECT_NEAR(limits.vel_limit_rev_s, 251.3 / (2 * std::numbers::pi), 1e-3);  // motor.speed_max
    EXPECT_FLOAT_EQ(limits.current_limit_a, 30.0f);
    EXPECT_TRUE(std::holds_alternative<cs::SetInputPos>(cmds[3].message.body));
    EXPECT_EQ(std::get<cs::SetAxisState>(cmds[4].message.body).requested_state,
              cs::axis_state::closed_loop_control);
    for (std::size_t k = 5; k < cmds.size(); ++k) {
      EXPECT_TRUE(std::holds_alternative<cs::SetInputPos>(cmds[k].message.body))
          << "only the hold targets (every 20 ms while waiting) before the first tick";
    }
  }
}

TEST(HardwareBackend, ActivationWaitsForAHeartbeatInClosedLoop) {
  MemRig rig;
  const Nanoseconds t0 = rig.clock.now();
  ASSERT_TRUE(rig.backend.activate().ok());
  // Closed loop is confirmed only by a heartbeat sent after the request (every 100 ms).
  Nanoseconds asked{0};
  for (const auto& c : rig.emu.log()) {
    if (const auto* s = std::get_if<cs::SetAxisState>(&c.message.body)) {
      if (s->requested_state == cs::axis_state::closed_loop_control) asked = std::max(asked, c.t);
    }
  }
  EXPECT_GT(asked, t0);
  EXPECT_GE(rig.clock.now() - asked, 1ms);
  EXPECT_LE(rig.clock.now() - asked, 120ms);
}

TEST(HardwareBackend, MissingAxisFailsActivationNamingIt) {
  EmulatorConfig ec;
  ec.node_ids = {0x0A, 0x0B, 0x0D, 0x0E, 0x0F, 0x10, 0x11};  // no 0x0C
  MemRig rig(ec);
  const Nanoseconds t0 = rig.clock.now();
  auto s = rig.backend.activate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "axis 0x0C (wheel 1 outer): no heartbeat within 1.0 s (is the board powered, on "
            "this bus, at this bit rate, with this node id?)");
  EXPECT_NEAR(ns_to_seconds(rig.clock.now() - t0), 1.0, 0.01);
  rig.clock.advance(1ms);
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::idle));
  EXPECT_FALSE(rig.backend.faulted()) << "a failed activation is not a latched fault";
}

TEST(HardwareBackend, AxisThatRefusesClosedLoopFailsActivationWithItsState) {
  EmulatorConfig ec;
  ec.calibrated = false;
  MemRig rig(ec);
  auto s = rig.backend.activate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "axis 0x0A (wheel 0 outer): refused CLOSED_LOOP_CONTROL (state IDLE, error "
            "0x00000001); every axis commanded IDLE");
}

TEST(HardwareBackend, CalibratesFirstWhenAsked) {
  EmulatorConfig ec;
  ec.calibrated = false;
  ec.calibration_time_s = 1.5;
  HardwareConfig hc;
  hc.calibrate = true;
  MemRig rig(ec, hc);
  auto s = rig.backend.activate();
  ASSERT_TRUE(s.ok()) << s.error().describe();
  const auto cmds = only<cs::SetAxisState>(commands_of(rig.emu, 0x0B));
  ASSERT_EQ(cmds.size(), 2u);
  EXPECT_EQ(std::get<cs::SetAxisState>(cmds[0].message.body).requested_state,
            cs::axis_state::full_calibration_sequence);
  EXPECT_EQ(std::get<cs::SetAxisState>(cmds[1].message.body).requested_state,
            cs::axis_state::closed_loop_control);
  EXPECT_GE(cmds[1].t - cmds[0].t, 1500ms);
}

TEST(HardwareBackend, SendsTargetsAt50HzInMotorTurns) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 50), 50);
  const auto robot = default_robot();
  for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
    const auto pos = only<cs::SetInputPos>(commands_of(s.rig.emu, node));
    // The hold targets of activation (one, then one every 20 ms while it waits), then one
    // per tick.
    ASSERT_GE(pos.size(), 51u);
    ASSERT_LE(pos.size(), 51u + 6u);
    for (std::size_t k = pos.size() - 49; k < pos.size(); ++k) {
      EXPECT_EQ(pos[k].t - pos[k - 1].t, 20ms) << int(node) << " tick " << k;
    }
  }
  // Rate feed-forward through the gearing: 0.5 rad/s at every hub.
  std::array<double, kHubCount> rate{};
  rate.fill(0.5);
  const auto expect_rev_s = kin::motor_turns_from_hubs(robot, rate);
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    const auto node = static_cast<std::uint8_t>(0x0A + hub);
    const auto last = std::get<cs::SetInputPos>(
        only<cs::SetInputPos>(commands_of(s.rig.emu, node)).back().message.body);
    EXPECT_NEAR(last.vel_ff_rev_s(), expect_rev_s[hub], 0.0006) << hub;
  }
  // Outer hub of wheel 0: 9:1 belt, direction +1: 0.5 rad/s is 0.716 rev/s at the motor.
  EXPECT_NEAR(expect_rev_s[0], 0.5 * 9.0 / (2 * std::numbers::pi), 1e-9);
}

TEST(HardwareBackend, OneHubRevolutionIsNineMotorTurnsSignedBySide) {
  MemRig rig;
  ASSERT_TRUE(rig.backend.activate().ok());
  HubTargets t{};
  t.pos_rad[outer_hub(0)] = 2 * std::numbers::pi;  // left
  t.pos_rad[outer_hub(1)] = 2 * std::numbers::pi;  // right: mirrored motors
  ASSERT_TRUE(rig.backend.write(t).ok());
  rig.clock.advance(1ms);
  EXPECT_FLOAT_EQ(static_cast<float>(rig.emu.axis(0x0A)->input_pos_rev), 9.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(rig.emu.axis(0x0C)->input_pos_rev), -9.0f);
  // Every axis gets exactly what the gearing says, planetary stage included.
  const auto turns = kin::motor_turns_from_hubs(default_robot(), t.pos_rad);
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    EXPECT_FLOAT_EQ(static_cast<float>(rig.emu.axes()[hub].input_pos_rev),
                    static_cast<float>(turns[hub]))
        << hub;
  }
}

TEST(HardwareBackend, ReadsHubAnglesBackFromTheMotors) {
  MemRig rig;
  ASSERT_TRUE(rig.backend.activate().ok());
  HubTargets t{};
  for (std::size_t hub = 0; hub < kHubCount; ++hub) t.pos_rad[hub] = 0.1 * (hub + 1.0);
  RobotState state;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(rig.backend.write(t).ok());
    ASSERT_TRUE(rig.backend.advance(0.02).ok());
    ASSERT_TRUE(rig.backend.read(state).ok());
  }
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    EXPECT_NEAR(state.hubs[hub].pos_rad, t.pos_rad[hub], 2e-3) << hub;
    EXPECT_NEAR(state.hubs[hub].vel_rad_s, 0.0, 1e-2) << hub;
  }
  EXPECT_NEAR(state.t_s, 50 * 0.02, 1e-9);
  EXPECT_FALSE(state.has_body_pose);
}

TEST(HardwareBackend, RunsAreBitIdentical) {
  auto run = [] {
    Started s;
    std::vector<RobotState> states;
    for (int i = 0; i < 40; ++i) {
      EXPECT_TRUE(s.loop.tick(DriveCommand{}).ok());
      states.push_back(s.loop.last().state);
    }
    return states;
  };
  EXPECT_EQ(run(), run());
}

// ---- safety, one event at a time ---------------------------------------------------------

void expect_all_idle_within(MemRig& rig, Nanoseconds event, Nanoseconds bound) {
  rig.clock.advance(1ms);  // the IDLE frames reach the boards
  const auto idle = rig.emu.all_idle_since();
  ASSERT_TRUE(idle.has_value()) << "not every axis is IDLE";
  EXPECT_GE(*idle, event) << "stopped before the event";
  EXPECT_LE(*idle - event, bound) << ns_to_seconds(*idle - event) << " s after the event";
}

TEST(HardwareBackendSafety, MissingHeartbeatsForThreePeriodsStopEverything) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 25), 25);
  s.rig.emu.drop_heartbeats(0x0C);
  const Nanoseconds dropped = s.rig.clock.now();
  const int ticks = run_until_fault(s.loop, 100);
  ASSERT_LT(ticks, 100);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::heartbeat_lost);
  EXPECT_EQ(fault->axis, "axis 0x0C (wheel 1 outer)");
  EXPECT_NE(fault->message.find("(limit 0.30 s)"), std::string::npos) << fault->message;
  const Nanoseconds event = s.rig.emu.axis(0x0C)->last_heartbeat_sent + 300ms;
  EXPECT_GT(event, dropped);
  expect_all_idle_within(s.rig, event, kSafetyBound);
  ASSERT_TRUE(s.loop.fault().has_value());
  EXPECT_NE(s.loop.fault()->message.find("heartbeat_lost"), std::string::npos);
}

// The window is a setting (serve --heartbeat-timeout): a shorter one detects the loss
// sooner, and every axis is IDLE within the safety bound of the detection.
TEST(HardwareBackendSafety, AShorterHeartbeatTimeoutDetectsTheLossSooner) {
  auto detect = [](double timeout_s) {
    HardwareConfig hc;
    hc.heartbeat_timeout_s = timeout_s;
    Started s({}, hc);
    EXPECT_EQ(run_until_fault(s.loop, 25), 25);
    s.rig.emu.drop_heartbeats(0x0C);
    EXPECT_LT(run_until_fault(s.loop, 100), 100);
    const auto fault = s.rig.backend.fault();
    EXPECT_TRUE(fault.has_value() && fault->kind == FaultKind::heartbeat_lost);
    const Nanoseconds detected = s.rig.clock.now();
    const Nanoseconds last = s.rig.emu.axis(0x0C)->last_heartbeat_sent;
    expect_all_idle_within(s.rig, detected - 1ms, kSafetyBound);
    return ns_to_seconds(detected - last);
  };
  const double fast_s = detect(0.15);
  const double slow_s = detect(0.3);
  RecordProperty("heartbeat_loss_detected_0_15_ms", std::to_string(fast_s * 1e3));
  RecordProperty("heartbeat_loss_detected_0_30_ms", std::to_string(slow_s * 1e3));
  EXPECT_GT(fast_s, 0.15);
  EXPECT_LE(fast_s, 0.15 + 0.025);  // the next 20 ms tick, and the stagger of the 1 ms steps
  EXPECT_GT(slow_s, 0.3);
  EXPECT_LE(slow_s, 0.3 + 0.025);
  EXPECT_LT(fast_s, slow_s - 0.1);
}

TEST(HardwareBackendSafety, AHeartbeatTimeoutShorterThanOneAndAHalfPeriodsIsRefused) {
  HardwareConfig hc;
  hc.heartbeat_timeout_s = 0.12;
  MemRig rig({}, hc);
  const auto s = rig.backend.configure();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "hardware.heartbeat_timeout_s");
}

TEST(HardwareBackendSafety, TwoMissedHeartbeatsAreTolerated) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  s.rig.emu.drop_next_heartbeats(0x0D, 2);  // a gap of three periods, not more
  ASSERT_EQ(run_until_fault(s.loop, 50), 50);
  EXPECT_FALSE(s.rig.backend.faulted()) << s.rig.backend.fault_reason();
  EXPECT_EQ(s.rig.emu.axis(0x0D)->heartbeats_to_drop, 0u);
  s.rig.emu.drop_next_heartbeats(0x0D, 3);  // the third one missing is one too many
  EXPECT_LT(run_until_fault(s.loop, 50), 50);
  EXPECT_EQ(s.rig.backend.fault()->kind, FaultKind::heartbeat_lost);
}

TEST(HardwareBackendSafety, AxisErrorInAHeartbeatStopsEverything) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  s.rig.emu.raise_error(0x0E, cs::axis_error_0_5::motor_failed, s.rig.clock.now());
  ASSERT_LT(run_until_fault(s.loop, 50), 50);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::axis_error);
  EXPECT_EQ(fault->describe(),
            "axis_error: axis 0x0E (wheel 2 outer): error 0x00000040 in heartbeat (state IDLE)");
  const auto seen = s.rig.emu.axis(0x0E)->first_error_heartbeat;
  ASSERT_TRUE(seen.has_value());
  expect_all_idle_within(s.rig, *seen, kSafetyBound);
}

TEST(HardwareBackendSafety, AxisLeavingClosedLoopStopsEverything) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  // Someone else on the bus idles one axis, without an error.
  s.rig.emu.handle(cs::encode({0x10, cs::SetAxisState{cs::axis_state::idle}}, cs::Firmware::v0_5),
                   s.rig.clock.now(), *s.rig.device);
  ASSERT_LT(run_until_fault(s.loop, 50), 50);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::axis_error);
  EXPECT_EQ(fault->axis, "axis 0x10 (wheel 3 outer)");
  EXPECT_EQ(fault->message, "left CLOSED_LOOP_CONTROL (now IDLE)");
}

TEST(HardwareBackendSafety, LostEncoderEstimatesStopEverything) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  s.rig.emu.drop_estimates(0x11);
  const Nanoseconds dropped = s.rig.clock.now();
  ASSERT_LT(run_until_fault(s.loop, 50), 50);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::estimate_lost);
  EXPECT_EQ(fault->axis, "axis 0x11 (wheel 3 inner)");
  expect_all_idle_within(s.rig, dropped + 250ms, kSafetyBound);
}

TEST(HardwareBackendSafety, BusReceiveErrorStopsEverything) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  const Nanoseconds broke = s.rig.clock.now();
  s.rig.host.break_receive(Error{"receive overrun: 17 frames lost", "mem:rig"});
  ASSERT_LT(run_until_fault(s.loop, 5), 5);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::bus_error);
  EXPECT_NE(fault->message.find("receive overrun"), std::string::npos) << fault->message;
  expect_all_idle_within(s.rig, broke, kSafetyBound);
}

TEST(HardwareBackendSafety, DeadBusIsReportedWithTheUndeliveredIdle) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  s.rig.bus.fail(Error{"bus-off", "mem:rig"});
  ASSERT_LT(run_until_fault(s.loop, 5), 5);
  const auto fault = s.rig.backend.fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::bus_error);
  EXPECT_NE(fault->message.find("bus-off"), std::string::npos);
  EXPECT_NE(fault->message.find("IDLE could not be sent"), std::string::npos) << fault->message;
  s.rig.backend.stop();  // still safe to call
}

TEST(HardwareBackendSafety, EmergencyStopIdlesAtOnceAndSaysWhy) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  const Nanoseconds asked = s.rig.clock.now();
  s.rig.backend.emergency_stop("deadman: no command for 0.50 s");
  expect_all_idle_within(s.rig, asked, kSafetyBound);
  EXPECT_LE(*s.rig.emu.all_idle_since() - asked, 1ms);
  EXPECT_EQ(run_until_fault(s.loop, 5), 0);
  EXPECT_EQ(s.rig.backend.fault_reason(), "stop_request: deadman: no command for 0.50 s");
  EXPECT_GE(s.rig.backend.fault()->t_s, 0.0);
}

// A hand on the wheels: every motor turns at a constant rate whatever the axis does (the
// plant overwrites the motion the motor model computed).
class TurnedByHand final : public AxisPlant {
 public:
  explicit TurnedByHand(double rate_rev_s) : rate_rev_s_(rate_rev_s) {}
  void attach(std::span<EmulatedAxis> axes) override {
    start_rev_.clear();
    for (const auto& a : axes) start_rev_.push_back(a.pos_rev);
    t_s_ = 0.0;
  }
  void step(std::span<EmulatedAxis> axes, double dt_s) override {
    t_s_ += dt_s;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      axes[i].pos_rev = start_rev_[i] + rate_rev_s_ * t_s_;
      axes[i].vel_rev_s = rate_rev_s_;
    }
  }

 private:
  double rate_rev_s_;
  double t_s_ = 0.0;
  std::vector<double> start_rev_;
};

TEST(HardwareBackendSafety, WhileFaultedObserveFollowsTheWheelsAndMovesNothing) {
  for (const bool request_estimates : {false, true}) {
    SCOPED_TRACE(request_estimates ? "estimates by RTR" : "cyclic estimates");
    HardwareConfig hc;
    hc.request_estimates = request_estimates;
    EmulatorConfig ec;
    if (request_estimates) ec.encoder_period_s = 1e6;  // no cyclic estimates: RTR answers only
    Started s(ec, hc);
    ASSERT_EQ(run_until_fault(s.loop, 10), 10);
    s.rig.backend.emergency_stop("e-stop");
    TurnedByHand hand(0.5);
    s.rig.emu.set_plant(&hand);
    RobotState before;
    ASSERT_TRUE(s.rig.backend.observe(before).ok());
    RobotState after = before;
    for (int i = 0; i < 50; ++i) {  // 1 s at 50 Hz
      s.rig.clock.advance(20ms);
      ASSERT_TRUE(s.rig.backend.observe(after).ok());
    }
    // Each hub moved as 0.5 motor turns per second make it (gearing and side signs).
    std::array<double, kHubCount> turned_rev{};
    turned_rev.fill(0.5 * (after.t_s - before.t_s));
    const auto expected = kin::hubs_from_motor_turns(default_robot(), turned_rev);
    for (std::size_t hub = 0; hub < kHubCount; ++hub) {
      EXPECT_NEAR(after.hubs[hub].pos_rad - before.hubs[hub].pos_rad, expected[hub], 0.02)
          << "hub " << hub;
    }
    EXPECT_NEAR(after.t_s - before.t_s, 1.0, 0.021);
    // Still latched, every axis still IDLE.
    RobotState ignored;
    EXPECT_FALSE(s.rig.backend.read(ignored).ok());
    EXPECT_TRUE(s.rig.emu.all_in_state(cs::axis_state::idle));
    s.rig.emu.set_plant(nullptr);
  }
}

TEST(HardwareBackendSafety, EmergencyStopFromAnotherThread) {
  Started s;
  std::atomic<bool> go{false};
  std::thread operator_thread([&] {
    while (!go.load()) std::this_thread::yield();
    std::this_thread::sleep_for(5ms);
    s.rig.backend.emergency_stop("e-stop pressed on the page");
  });
  go.store(true);
  int ticks = 0;
  while (ticks < 1'000'000 && s.loop.tick(DriveCommand{}).ok()) ++ticks;
  operator_thread.join();
  EXPECT_LT(ticks, 1'000'000);
  EXPECT_EQ(s.rig.backend.fault()->kind, FaultKind::stop_request);
  s.rig.clock.advance(1ms);
  EXPECT_TRUE(s.rig.emu.all_in_state(cs::axis_state::idle));
}

TEST(HardwareBackendSafety, NonFiniteTargetStopsEverything) {
  MemRig rig;
  ASSERT_TRUE(rig.backend.activate().ok());
  HubTargets t{};
  t.vel_rad_s[5] = std::nan("");
  auto s = rig.backend.write(t);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(rig.backend.fault()->kind, FaultKind::bad_target);
  EXPECT_EQ(rig.backend.fault()->axis, "axis 0x0F (wheel 2 inner)");
  rig.clock.advance(1ms);
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::idle));
}

TEST(HardwareBackendSafety, RefusesToReactivateUntilTheFaultIsCleared) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 5), 5);
  s.rig.backend.emergency_stop("SIGINT");
  EXPECT_EQ(run_until_fault(s.loop, 5), 0);
  auto again = s.loop.start(2);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("refusing to activate after a fault (stop_request: SIGINT)"),
            std::string::npos)
      << again.error().message;
  s.rig.clock.advance(1ms);
  EXPECT_TRUE(s.rig.emu.all_in_state(cs::axis_state::idle)) << "refusing never enables anything";
  s.rig.backend.clear_fault();
  EXPECT_EQ(s.rig.backend.fault_reason(), "");
  auto s3 = s.loop.start(3);
  ASSERT_TRUE(s3.ok()) << s3.error().describe();
  EXPECT_TRUE(s.rig.emu.all_in_state(cs::axis_state::closed_loop_control));
  EXPECT_EQ(run_until_fault(s.loop, 10), 10);
}

TEST(HardwareBackendSafety, StopIsSafeAnyTimeAndIdempotent) {
  MemRig rig;
  rig.backend.stop();  // before configure
  rig.backend.stop();
  rig.clock.advance(1ms);
  EXPECT_EQ(only<cs::SetAxisState>(commands_of(rig.emu, 0x0A)).size(), 2u);
  RobotState state;
  EXPECT_FALSE(rig.backend.read(state).ok());  // not configured
  ASSERT_TRUE(rig.backend.activate().ok());
  rig.backend.stop();
  rig.backend.stop();
  rig.clock.advance(1ms);
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::idle));
  EXPECT_FALSE(rig.backend.faulted()) << "a plain stop latches nothing";
  EXPECT_FALSE(rig.backend.write(HubTargets{}).ok());
  EXPECT_TRUE(rig.backend.read(state).ok()) << "state can still be read while stopped";
  ASSERT_TRUE(rig.backend.activate().ok());
  EXPECT_TRUE(rig.emu.all_in_state(cs::axis_state::closed_loop_control));
}

TEST(HardwareBackend, StartingTheLoopAgainWhileActiveChangesNothing) {
  Started s;
  ASSERT_EQ(run_until_fault(s.loop, 5), 5);
  ASSERT_TRUE(s.loop.start(2).ok());
  EXPECT_EQ(run_until_fault(s.loop, 20), 20);
  EXPECT_FALSE(s.rig.backend.faulted()) << s.rig.backend.fault_reason();
}

TEST(HardwareBackend, RefusesDuplicateNodeIds) {
  auto robot = default_robot();
  robot.wheels[3].inner_axis.node_id = robot.wheels[0].outer_axis.node_id;
  auto [a, b] = MemoryBus::pair();
  ManualClock clock;
  HardwareBackend backend(robot, *a, clock);
  auto s = backend.configure();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "wheels[3].inner_axis.node_id");
}

TEST(HardwareBackend, AdvanceKeepsTheTickGridAndSkipsAStall) {
  MemRig rig;
  ASSERT_TRUE(rig.backend.activate().ok());
  const Nanoseconds t0 = rig.clock.now();
  ASSERT_TRUE(rig.backend.advance(0.02).ok());
  EXPECT_EQ(rig.clock.now() - t0, 20ms);
  rig.clock.advance(5ms);  // work inside the tick does not shift the grid
  ASSERT_TRUE(rig.backend.advance(0.02).ok());
  EXPECT_EQ(rig.clock.now() - t0, 40ms);
  rig.clock.advance(100ms);  // a stall of five periods
  ASSERT_TRUE(rig.backend.advance(0.02).ok());
  EXPECT_EQ(rig.backend.counters().overruns, 1u);
  EXPECT_EQ(rig.clock.now() - t0, 140ms) << "no burst of catch-up ticks";
  EXPECT_FALSE(rig.backend.advance(0.0).ok());
}

}  // namespace
}  // namespace wheg::hardware::test
