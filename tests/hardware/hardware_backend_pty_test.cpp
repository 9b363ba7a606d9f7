// HardwareBackend against the ODrive emulator over a real pseudo-terminal pair: the backend
// is an SLCAN host on one end, the emulator an SLCAN adapter on the other, in its own thread,
// both on the real monotonic clock. Safety bounds are the behaviour under test (100 ms);
// everything else has generous margins.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <numeric>
#include <random>
#include <thread>

#include "test_support.hpp"

namespace wheg::hardware::test {
namespace {

using namespace std::chrono_literals;

constexpr Nanoseconds kSafetyBound = 100ms;

int run_until_fault(ControlLoop& loop, int max_ticks) {
  for (int i = 0; i < max_ticks; ++i) {
    if (!loop.tick(DriveCommand{})) return i;
  }
  return max_ticks;
}

// Waits (real time) until the emulator has every axis IDLE; returns when that began.
std::optional<Nanoseconds> wait_all_idle(PtyRig& rig, Nanoseconds timeout) {
  const Nanoseconds end = rig.clock.now() + timeout;
  while (rig.clock.now() < end) {
    auto t = rig.runner->with([](OdriveEmulator& e) { return e.all_idle_since(); });
    if (t) return t;
    std::this_thread::sleep_for(1ms);
  }
  return std::nullopt;
}

// The safety bound is real time on a shared two-core machine, where another process can
// take a core from either thread for 100 ms. The bound must hold in one of three runs; every
// run must stop the robot for the right reason. (The ManualClock tests check the bound
// exactly, with no scheduler in the way.)
template <typename Attempt>
void expect_within_bound_in_one_of_three(Attempt attempt) {
  std::vector<double> seen_s;
  for (int i = 0; i < 3; ++i) {
    const std::optional<Nanoseconds> latency = attempt();
    if (!latency) return;  // the attempt failed its own checks; they have been reported
    seen_s.push_back(ns_to_seconds(*latency));
    if (*latency <= kSafetyBound) {
      ::testing::Test::RecordProperty("idle_after_event_ms", std::to_string(seen_s.back() * 1e3));
      return;
    }
  }
  std::string all;
  for (double x : seen_s) all += std::to_string(x * 1e3) + " ms ";
  ADD_FAILURE() << "every axis IDLE later than 100 ms after the event in three runs: " << all;
}

struct PtyStarted {
  explicit PtyStarted(EmulatorConfig ec = {}, HardwareConfig hc = {})
      : rig(std::move(ec), hc), loop(*rig.backend, controller, 0.02) {
    auto s = loop.start(1);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  }
  PtyRig rig;
  RampController controller{0.5};
  ControlLoop loop;
};

TEST(HardwareBackendPty, ActivatesInOrderAndStreamsTargetsAt50Hz) {
  PtyStarted s;
  ASSERT_EQ(s.rig.backend->phase(), HardwareBackend::Phase::active);
  ASSERT_EQ(run_until_fault(s.loop, 50), 50);
  // The ticks' targets carry the ramp's rate; activation's hold targets carry none.
  const auto ticks = [](const std::vector<ReceivedCommand>& cmds) {
    std::vector<ReceivedCommand> out;
    for (const auto& c : only<cs::SetInputPos>(cmds)) {
      if (std::get<cs::SetInputPos>(c.message.body).vel_ff_mrev_s != 0) out.push_back(c);
    }
    return out;
  };
  // Let the last targets cross the pty (a busy machine may hold them a while).
  for (int i = 0; i < 500; ++i) {
    const std::size_t n =
        s.rig.runner->with([&](OdriveEmulator& e) { return ticks(commands_of(e, 0x11)).size(); });
    if (n >= 50) break;
    std::this_thread::sleep_for(1ms);
  }
  s.rig.runner->with([&](OdriveEmulator& emu) {
    EXPECT_TRUE(emu.all_in_state(cs::axis_state::closed_loop_control));
    for (std::uint8_t node = 0x0A; node <= 0x11; ++node) {
      const auto cmds = commands_of(emu, node);
      ASSERT_GE(cmds.size(), 5u);
      EXPECT_TRUE(std::holds_alternative<cs::ClearErrors>(cmds[0].message.body));
      EXPECT_TRUE(std::holds_alternative<cs::SetControllerMode>(cmds[1].message.body));
      EXPECT_TRUE(std::holds_alternative<cs::SetLimits>(cmds[2].message.body));
      EXPECT_TRUE(std::holds_alternative<cs::SetInputPos>(cmds[3].message.body));
      EXPECT_EQ(std::get<cs::SetAxisState>(cmds[4].message.body).requested_state,
                cs::axis_state::closed_loop_control);
      const auto pos = ticks(cmds);
      ASSERT_EQ(pos.size(), 50u) << int(node);
      std::vector<double> periods_s;
      for (std::size_t k = 1; k < pos.size(); ++k) {
        periods_s.push_back(ns_to_seconds(pos[k].t - pos[k - 1].t));
      }
      // Mean and median only: a loaded machine may stall a thread now and then, and the
      // period jitter is the benchmark's business (bench/hardware/hardware_jitter).
      const double mean = std::accumulate(periods_s.begin(), periods_s.end(), 0.0) /
                          static_cast<double>(periods_s.size());
      EXPECT_NEAR(mean, 0.020, 0.002) << int(node);
      std::nth_element(periods_s.begin(), periods_s.begin() + periods_s.size() / 2,
                       periods_s.end());
      EXPECT_NEAR(periods_s[periods_s.size() / 2], 0.020, 0.001) << int(node);
    }
  });
  // The emulator's motors followed: hub angles read back move with the ramp.
  EXPECT_GT(s.loop.last().state.hubs[0].pos_rad, 0.2);
}

TEST(HardwareBackendPty, MissingHeartbeatsStopEverythingWithin100ms) {
  expect_within_bound_in_one_of_three([]() -> std::optional<Nanoseconds> {
    PtyStarted s;
    EXPECT_EQ(run_until_fault(s.loop, 10), 10);
    s.rig.runner->with([](OdriveEmulator& e) { e.drop_heartbeats(0x0C); });
    EXPECT_LT(run_until_fault(s.loop, 100), 100);
    const auto fault = s.rig.backend->fault();
    if (!fault) {
      ADD_FAILURE() << "no fault";
      return std::nullopt;
    }
    EXPECT_EQ(fault->kind, FaultKind::heartbeat_lost);
    EXPECT_EQ(fault->axis, "axis 0x0C (wheel 1 outer)");
    const auto idle = wait_all_idle(s.rig, 500ms);
    if (!idle) {
      ADD_FAILURE() << "not every axis went IDLE";
      return std::nullopt;
    }
    const Nanoseconds event = s.rig.runner->with([](OdriveEmulator& e) {
      return e.axis(0x0C)->last_heartbeat_sent;
    }) + 300ms;
    EXPECT_GE(*idle, event) << "stopped before three periods had passed";
    return *idle - event;
  });
}

TEST(HardwareBackendPty, AxisErrorStopsEverythingWithin100ms) {
  expect_within_bound_in_one_of_three([]() -> std::optional<Nanoseconds> {
    PtyStarted s;
    EXPECT_EQ(run_until_fault(s.loop, 10), 10);
    s.rig.runner->with([&](OdriveEmulator& e) {
      e.raise_error(0x0F, cs::axis_error_0_5::motor_failed, s.rig.clock.now());
    });
    EXPECT_LT(run_until_fault(s.loop, 50), 50);
    const auto fault = s.rig.backend->fault();
    if (!fault) {
      ADD_FAILURE() << "no fault";
      return std::nullopt;
    }
    EXPECT_EQ(fault->kind, FaultKind::axis_error);
    EXPECT_EQ(fault->axis, "axis 0x0F (wheel 2 inner)");
    const auto idle = wait_all_idle(s.rig, 500ms);
    const auto seen =
        s.rig.runner->with([](OdriveEmulator& e) { return e.axis(0x0F)->first_error_heartbeat; });
    if (!idle || !seen) {
      ADD_FAILURE() << "not every axis went IDLE, or no error heartbeat";
      return std::nullopt;
    }
    return *idle - *seen;
  });
}

TEST(HardwareBackendPty, EmergencyStopFromAnotherThreadWithin100ms) {
  expect_within_bound_in_one_of_three([]() -> std::optional<Nanoseconds> {
    PtyStarted s;
    std::atomic<Nanoseconds::rep> asked{0};
    std::thread op([&] {
      std::this_thread::sleep_for(150ms);
      asked.store(s.rig.clock.now().count());
      s.rig.backend->emergency_stop("e-stop pressed on the page");
    });
    const int ticks = run_until_fault(s.loop, 200);
    op.join();
    EXPECT_LT(ticks, 200);
    EXPECT_EQ(s.rig.backend->fault_reason(), "stop_request: e-stop pressed on the page");
    const auto idle = wait_all_idle(s.rig, 500ms);
    if (!idle) {
      ADD_FAILURE() << "not every axis went IDLE";
      return std::nullopt;
    }
    return *idle - Nanoseconds(asked.load());
  });
}

TEST(HardwareBackendPty, GarbledStreamStopsTheRobotAndSaysWhy) {
  expect_within_bound_in_one_of_three([]() -> std::optional<Nanoseconds> {
    PtyStarted s;
    EXPECT_EQ(run_until_fault(s.loop, 10), 10);
    std::mt19937_64 rng(3);
    std::string junk(3000, '\0');
    for (auto& c : junk) c = static_cast<char>(rng() % 3 == 0 ? '\r' : rng());
    const Nanoseconds injected = s.rig.clock.now();
    EXPECT_TRUE(s.rig.adapter->write_raw(junk).ok());
    EXPECT_LT(run_until_fault(s.loop, 50), 50);
    const auto fault = s.rig.backend->fault();
    if (!fault) {
      ADD_FAILURE() << "no fault";
      return std::nullopt;
    }
    EXPECT_EQ(fault->kind, FaultKind::bus_error);
    EXPECT_NE(fault->message.find("garbled input"), std::string::npos) << fault->message;
    // The link itself still carries the IDLE commands.
    const auto idle = wait_all_idle(s.rig, 500ms);
    if (!idle) {
      ADD_FAILURE() << "not every axis went IDLE";
      return std::nullopt;
    }
    return *idle - injected;
  });
}

TEST(HardwareBackendPty, LostLinkStopsTheLoopAndTheWatchdogIdlesTheMotors) {
  EmulatorConfig ec;
  ec.watchdog_timeout_s = 0.2;  // what docs/hardware.md asks of the real boards
  PtyStarted s(ec);
  ASSERT_EQ(run_until_fault(s.loop, 10), 10);
  s.rig.runner->close_bus();
  const Nanoseconds cut = s.rig.clock.now();
  ASSERT_LT(run_until_fault(s.loop, 50), 50);
  const auto fault = s.rig.backend->fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->kind, FaultKind::bus_error);
  EXPECT_NE(fault->message.find("link lost"), std::string::npos) << fault->message;
  EXPECT_NE(fault->message.find("IDLE could not be sent"), std::string::npos) << fault->message;
  s.rig.backend->stop();  // safe on a dead link
  const auto idle = wait_all_idle(s.rig, 1s);
  ASSERT_TRUE(idle.has_value());
  EXPECT_LE(*idle - cut, 400ms);
  s.rig.runner->with([](OdriveEmulator& e) {
    EXPECT_EQ(e.axes()[0].error, cs::axis_error_0_5::watchdog_timer_expired);
  });
}

TEST(HardwareBackendPty, SilentBoardsFailActivationNamingTheFirstAxis) {
  EmulatorConfig ec;
  PtyRig rig(ec);
  rig.runner->with([](OdriveEmulator& e) { e.set_silent(true); });
  auto s = rig.backend->activate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("axis 0x0A (wheel 0 outer): no heartbeat within 1.0 s"),
            std::string::npos)
      << s.error().message;
}

}  // namespace
}  // namespace wheg::hardware::test
