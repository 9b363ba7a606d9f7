// A plugin fault inside the ControlLoop stops the backend (the robot's safe state).

#include <gtest/gtest.h>

#include <wheg/core/control_loop.hpp>

#include "test_support.hpp"

namespace wheg::test {
namespace {

// Feeds the targets back as the measured hubs and counts stop() calls.
class EchoBackend final : public Backend {
 public:
  Status configure() override { return {}; }
  Status activate() override { return {}; }
  Status read(RobotState& state) override {
    state = state_;
    return {};
  }
  Status write(const HubTargets& targets) override {
    for (std::size_t h = 0; h < kHubCount; ++h) state_.hubs[h].pos_rad = targets.pos_rad[h];
    return {};
  }
  Status advance(double dt_s) override {
    state_.t_s += dt_s;
    return {};
  }
  void stop() noexcept override { ++stops; }

  RobotState state_ = collapsed_start();
  int stops = 0;
};

TEST(ControllerInLoop, BuiltinRunsInTheControlLoop) {
  auto c = make("kuramoto");
  ASSERT_TRUE(c);
  EchoBackend backend;
  ControlLoop loop(backend, *c, 0.02);
  ASSERT_TRUE(loop.start(3));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(loop.tick({0.15, 0.0, 0.10, WheelMode::legged}));
  EXPECT_GT(backend.state_.hubs[0].pos_rad, 0.5);
  EXPECT_EQ(backend.stops, 0);
}

TEST(ControllerInLoop, NonFiniteOutputStopsTheRobot) {
  auto lib =
      controllers::load_plugin(std::string(WHEG_BROKEN_PLUGIN_DIR) + "/nan_output/nan_output.so");
  ASSERT_TRUE(lib.ok()) << lib.error().describe();
  auto c = controllers::create_controller(*lib, paper_robot());
  ASSERT_TRUE(c.ok());
  EchoBackend backend;
  ControlLoop loop(backend, **c, 0.02);
  ASSERT_TRUE(loop.start(1));
  EXPECT_TRUE(loop.tick({}));
  EXPECT_TRUE(loop.tick({}));
  EXPECT_FALSE(loop.tick({}));
  EXPECT_EQ(backend.stops, 1);
  ASSERT_TRUE(loop.fault());
  EXPECT_EQ(loop.fault()->source, "controller.update");
  EXPECT_NE(loop.fault()->message.find("nan_output.so"), std::string::npos)
      << loop.fault()->message;
}

TEST(ControllerInLoop, RefusedCommandStopsTheRobot) {
  auto c = make("vanderpol");
  ASSERT_TRUE(c);
  EchoBackend backend;
  ControlLoop loop(backend, *c, 0.02);
  ASSERT_TRUE(loop.start(1));
  EXPECT_TRUE(loop.tick({0.15, 0.0, 0.10, WheelMode::legged}));
  EXPECT_FALSE(loop.tick({0.15, 0.2, 0.10, WheelMode::legged}));
  EXPECT_EQ(backend.stops, 1);
  EXPECT_NE(loop.fault()->message.find("straight"), std::string::npos);
}

}  // namespace
}  // namespace wheg::test
