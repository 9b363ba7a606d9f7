// The loop's ordering and fault handling, with a scripted backend and controller (test
// doubles isolate the loop; the real backends have their own tests).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <wheg/core/control_loop.hpp>

namespace wheg {
namespace {

struct ScriptedBackend final : Backend {
  std::vector<std::string> calls;
  double t_s = 0.0;
  int fail_read_at = -1;
  int reads = 0;
  int stops = 0;
  HubTargets written{};

  Status configure() override {
    calls.push_back("configure");
    return {};
  }
  Status activate() override {
    calls.push_back("activate");
    return {};
  }
  Status read(RobotState& state) override {
    calls.push_back("read");
    if (reads++ == fail_read_at) return Error{"bus silent", "can0"};
    state.t_s = t_s;
    return {};
  }
  Status write(const HubTargets& targets) override {
    calls.push_back("write");
    written = targets;
    return {};
  }
  Status advance(double dt_s) override {
    calls.push_back("advance");
    t_s += dt_s;
    return {};
  }
  void stop() noexcept override { ++stops; }
};

struct RampController final : Controller {
  std::vector<std::string> names{"t_seen"};
  std::vector<double> values{0.0};
  bool emit_nan = false;
  std::uint64_t seed = 0;

  std::string_view name() const override { return "ramp"; }
  Status reset(std::uint64_t s, const RobotState&) override {
    seed = s;
    return {};
  }
  Status update(const ControllerInput& in, HubTargets& out) override {
    values[0] = in.state.t_s;
    for (auto& p : out.pos_rad) p = in.command.v_m_s * in.state.t_s;
    if (emit_nan) out.pos_rad[3] = std::numeric_limits<double>::quiet_NaN();
    return {};
  }
  std::span<const std::string> state_names() const override { return names; }
  std::span<const double> state_values() const override { return values; }
};

TEST(ControlLoop, RunsReadUpdateWriteAdvanceInOrder) {
  ScriptedBackend backend;
  RampController controller;
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(42).ok());
  EXPECT_EQ(controller.seed, 42u);

  DriveCommand cmd;
  cmd.v_m_s = 0.5;
  ASSERT_TRUE(loop.tick(cmd).ok());
  ASSERT_TRUE(loop.tick(cmd).ok());
  const std::vector<std::string> expected{"configure", "activate", "read",  "read",   "write",
                                          "advance",   "read",     "write", "advance"};
  EXPECT_EQ(backend.calls, expected);
  EXPECT_EQ(loop.last().seq, 2u);
  EXPECT_DOUBLE_EQ(loop.last().state.t_s, 0.02);
  EXPECT_DOUBLE_EQ(backend.written.pos_rad[0], 0.5 * 0.02);
  EXPECT_EQ(backend.stops, 0);
}

TEST(ControlLoop, NonFiniteTargetStopsTheRobotAndLatches) {
  ScriptedBackend backend;
  RampController controller;
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(1).ok());
  controller.emit_nan = true;
  auto s = loop.tick({});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("hub 3"), std::string::npos);
  EXPECT_EQ(backend.stops, 1);
  EXPECT_TRUE(loop.faulted());
  EXPECT_EQ(loop.fault()->source, "controller.update");

  // Latched: no more writes until restarted.
  controller.emit_nan = false;
  const auto writes_before = backend.calls.size();
  EXPECT_FALSE(loop.tick({}).ok());
  EXPECT_EQ(backend.calls.size(), writes_before);
  ASSERT_TRUE(loop.start(1).ok());
  EXPECT_TRUE(loop.tick({}).ok());
}

TEST(ControlLoop, BackendFaultNamesItsSource) {
  ScriptedBackend backend;
  backend.fail_read_at = 2;
  RampController controller;
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(1).ok());
  EXPECT_TRUE(loop.tick({}).ok());
  auto s = loop.tick({});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(loop.fault()->source, "backend.read");
  EXPECT_NE(loop.fault()->message.find("bus silent"), std::string::npos);
  EXPECT_EQ(backend.stops, 1);
}

}  // namespace
}  // namespace wheg
