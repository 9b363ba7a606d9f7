// The session runner over a backend that needs no physics and no CAN: the hubs follow their
// targets. What the runner itself promises (thread, pacing, faults and their policies,
// controller switching), fast enough for the unit label and the sanitizer builds.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include <wheg/core/session_runner.hpp>

#include "session_test_support.hpp"

namespace wheg {
namespace {

using namespace std::chrono_literals;
using test::action;
using test::eventually;
using test::has_event;

// Hubs that are where they were told to be; advance() moves time. A fault can be injected.
class FollowBackend final : public Backend {
 public:
  Status configure() override {
    ++configures;
    return {};
  }
  Status activate() override { return {}; }
  Status read(RobotState& state) override {
    state.t_s = t_s_;
    for (std::size_t i = 0; i < kHubCount; ++i) state.hubs[i].pos_rad = pos_[i];
    if (fail_reads.load()) return Error{"encoder lost", "hub 3"};
    return {};
  }
  Status write(const HubTargets& targets) override {
    pos_ = targets.pos_rad;
    return {};
  }
  Status advance(double dt_s) override {
    t_s_ += dt_s;
    return {};
  }
  void stop() noexcept override { ++stops; }
  std::atomic<bool> fail_reads{false};
  std::atomic<int> stops{0};
  int configures = 0;

 private:
  double t_s_ = 0.0;
  std::array<double, kHubCount> pos_{};
};

class TestBackend final : public SessionBackend {
 public:
  explicit TestBackend(SessionPolicy policy) : policy_(std::move(policy)) {}
  SessionPolicy policy() const override { return policy_; }
  Backend& backend() override { return robot; }
  std::string scene_name() const override { return "test"; }
  std::string scene_json() const override { return "{}"; }
  std::uint64_t scene_revision() const override { return 1; }
  void describe(const TickRecord&, const RobotState&, Snapshot&) override {}
  void emergency_stop(std::string_view reason) override {
    std::lock_guard lock(mutex_);
    reason_ = std::string(reason);
  }
  std::string fault_reason() const override {
    std::lock_guard lock(mutex_);
    return reason_;
  }
  Status reset(std::uint64_t) override {
    ++resets;
    robot.fail_reads = false;
    std::lock_guard lock(mutex_);
    reason_.clear();
    return {};
  }
  FollowBackend robot;
  std::atomic<int> resets{0};

 private:
  SessionPolicy policy_;
  mutable std::mutex mutex_;
  std::string reason_;
};

struct Made {
  std::unique_ptr<SessionRunner> session;
  TestBackend* backend = nullptr;
};

Made make(SessionPolicy policy = {}, double rate = 0.0) {
  SessionRunnerConfig config;
  config.robot_name = "test";
  config.settings.controller = "ramp";
  config.settings.rate = rate;
  config.settings.data_dir = std::filesystem::temp_directory_path();
  auto backend = std::make_unique<TestBackend>(std::move(policy));
  TestBackend* raw = backend.get();
  auto s = SessionRunner::create(config, test::ramp_catalog(), std::move(backend));
  EXPECT_TRUE(s) << (s ? "" : s.error().describe());
  return {std::move(s).value(), raw};
}

TEST(SessionRunner, RefusesABadConfigurationNamingTheField) {
  SessionRunnerConfig config;
  config.settings.controller = "nope";
  auto a = SessionRunner::create(config, test::ramp_catalog(),
                                 std::make_unique<TestBackend>(SessionPolicy{}));
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().field, "controller");
  config.settings.controller = "ramp";
  config.settings.params = {{"rate_rad_s", 11.0}};
  auto b = SessionRunner::create(config, test::ramp_catalog(),
                                 std::make_unique<TestBackend>(SessionPolicy{}));
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().field, "params.rate_rad_s");
  config.settings.params = {};
  config.settings.period_s = 0.0;
  auto c = SessionRunner::create(config, test::ramp_catalog(),
                                 std::make_unique<TestBackend>(SessionPolicy{}));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().field, "period_s");
}

TEST(SessionRunner, TickNumberAndCommandCarryOnAcrossSwitchesAndResets) {
  auto m = make();
  ASSERT_TRUE(m.session->start());
  DriveRequest d;
  d.command.v_m_s = 0.3;
  d.command.h_m = 0.11;
  d.received = std::chrono::steady_clock::now();
  d.deadman_s = 60.0;
  ASSERT_TRUE(m.session->drive(d));
  ASSERT_TRUE(eventually([&] { return m.session->latest()->command.v_m_s == 0.3; }));
  std::uint64_t seq = m.session->latest()->seq;
  ControllerChange change;
  change.name = "ramp_v1";
  ASSERT_TRUE(m.session->change_controller(change));
  EXPECT_GE(m.session->latest()->seq, seq);
  EXPECT_EQ(m.session->latest()->command.h_m, 0.11);
  seq = m.session->latest()->seq;
  ASSERT_TRUE(m.session->sim(action(SimActionKind::reset)));
  EXPECT_GE(m.session->latest()->seq, seq);
  EXPECT_EQ(m.backend->resets.load(), 1);
}

TEST(SessionRunner, SetParamsKeepsStateAndOneCheckRefusesBadValues) {
  auto m = make();
  ASSERT_TRUE(m.session->start());
  ASSERT_TRUE(eventually([&] { return m.session->latest()->controller_state_values[0] > 0.4; }));
  ControllerChange change;
  change.params = {{"rate_rad_s", 1.5}};
  ASSERT_TRUE(m.session->change_controller(change));
  EXPECT_GT(m.session->latest()->controller_state_values[0], 0.4) << "state lost";
  EXPECT_TRUE(has_event(*m.session, "params_changed"));
  change.params = {{"rate_rad_s", -1.0}};
  auto bad = m.session->change_controller(change);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, "out_of_range");
  EXPECT_EQ(bad.error().message, "must be in [0, 2] rad/s");
  EXPECT_EQ(m.session->controllers().values[0].value, 1.5);
}

TEST(SessionRunner, ControllerFaultStopsTheBackendOnceAndReportsOnce) {
  auto m = make();
  ASSERT_TRUE(m.session->start());
  DriveRequest d;
  d.command.v_m_s = 0.95;  // the controller refuses it
  d.received = std::chrono::steady_clock::now();
  ASSERT_TRUE(m.session->drive(d));
  ASSERT_TRUE(eventually([&] { return m.session->status().faulted; }));
  std::this_thread::sleep_for(50ms);
  int faults = 0;
  for (const auto& e : m.session->events_after(0, 1000).events) faults += e.code == "fault";
  EXPECT_EQ(faults, 1);
  EXPECT_NE(m.session->status().fault.find("controller.update"), std::string::npos)
      << m.session->status().fault;
  EXPECT_GE(m.backend->robot.stops.load(), 1);
  // The simulation's policy: a new controller starts the loop again.
  ControllerChange change;
  change.name = "ramp_v1";
  m.session->stop_motion();
  ASSERT_TRUE(m.session->change_controller(change));
  EXPECT_FALSE(m.session->status().faulted);
}

TEST(SessionRunner, LatchedFaultsHoldUntilReset) {
  SessionPolicy policy;
  policy.pause_is_emergency_stop = true;
  policy.faults_latch = true;
  policy.real_time_only = true;
  auto m = make(policy, 1.0);
  ASSERT_TRUE(m.session->start());
  m.backend->robot.fail_reads = true;
  ASSERT_TRUE(eventually([&] { return m.session->status().faulted; }));
  EXPECT_FALSE(m.session->sim(action(SimActionKind::resume)));
  ControllerChange change;
  change.name = "ramp_v1";
  auto refused = m.session->change_controller(change);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, "faulted");
  EXPECT_FALSE(m.session->sim(action(SimActionKind::step)));
  ASSERT_TRUE(m.session->sim(action(SimActionKind::reset)));
  EXPECT_FALSE(m.session->status().faulted) << m.session->status().fault;
  ASSERT_TRUE(m.session->sim(action(SimActionKind::pause)));
  EXPECT_TRUE(m.session->status().faulted) << "pause is the emergency stop here";
  EXPECT_TRUE(has_event(*m.session, "emergency_stop"));
}

TEST(SessionRunner, StopIsIdempotentAndIdlesTheMotors) {
  auto m = make();
  ASSERT_TRUE(m.session->start());
  ASSERT_TRUE(eventually([&] { return m.session->latest()->seq > 3; }));
  m.session->stop();
  const int stops = m.backend->robot.stops.load();
  EXPECT_GE(stops, 1);
  const auto seq = m.session->latest()->seq;
  std::this_thread::sleep_for(30ms);
  EXPECT_EQ(m.session->latest()->seq, seq) << "ticks after stop()";
  m.session->stop();
}

}  // namespace
}  // namespace wheg
