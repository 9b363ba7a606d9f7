#include <cmath>
#include <limits>

#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

TEST(Blowup, NonFiniteTorqueStopsWithTimeAndBody) {
  auto world = World::create(paper_robot(), scene("flat"), {});
  ASSERT_TRUE(world.ok());
  for (int i = 0; i < 10; ++i) ASSERT_TRUE((*world)->step().ok());
  std::array<double, kHubCount> torque{};
  torque[outer_hub(2)] = std::numeric_limits<double>::quiet_NaN();
  (*world)->set_motor_torques(torque);
  const Status s = (*world)->step();
  ASSERT_FALSE(s.ok());
  const std::string why = s.error().describe();
  EXPECT_NE(why.find("t = 0.01 s"), std::string::npos) << why;
  EXPECT_NE(why.find("non-finite motor torque"), std::string::npos) << why;
  EXPECT_NE(why.find("wheel2.outer_hub"), std::string::npos) << why;
  // The world stays failed.
  const Status again = (*world)->step();
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().describe(), why);
}

TEST(Blowup, AbsurdTorqueIsCaughtBeforeItIsNaN) {
  auto world = World::create(paper_robot(), scene("flat"), {});
  ASSERT_TRUE(world.ok());
  std::array<double, kHubCount> torque{};
  torque[inner_hub(1)] = 1e9;  // motor side, through 9:1 and the planetary stage
  (*world)->set_motor_torques(torque);
  Status s;
  int steps = 0;
  while (s.ok() && steps < 200) {
    s = (*world)->step();
    ++steps;
  }
  ASSERT_FALSE(s.ok()) << "no blow-up reported in 200 steps";
  const std::string why = s.error().describe();
  EXPECT_NE(why.find("diverged at t = "), std::string::npos) << why;
  EXPECT_NE(why.find("wheel"), std::string::npos) << why;
  EXPECT_EQ(s.error().field, "physics");
}

TEST(Blowup, TheControlLoopReportsItAsAFault) {
  const RobotDescription robot = paper_robot();
  SimBackend backend(robot, scene("flat"), {});
  ConstantDrive controller(robot);
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(1).ok());
  ASSERT_TRUE(loop.tick({}).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  backend.world()->add_chassis_force({nan, 0.0, 0.0});
  const Status s = loop.tick({});
  ASSERT_FALSE(s.ok());
  ASSERT_TRUE(loop.faulted());
  EXPECT_EQ(loop.fault()->source, "backend.advance");
  EXPECT_NE(loop.fault()->message.find("chassis"), std::string::npos) << loop.fault()->message;
  EXPECT_NE(loop.fault()->message.find("t = 0.02 s"), std::string::npos) << loop.fault()->message;
  for (const auto& axis : backend.axes()) EXPECT_EQ(axis.mode(), AxisMode::idle);
}

TEST(Blowup, DrivingOffTheTerrainIsReported) {
  Scene sc = scene("uniform-1");
  sc.terrain.size_m = {1.6, 2.0};
  sc.terrain.centre_m = {0.3, 0.0};
  DriveSpec spec;
  spec.fidelity = Fidelity::reduced;
  spec.command = {0.4, 0.0, 0.1, WheelMode::legged};
  spec.duration_s = 5.0;
  const auto r = drive(sc, spec);
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.error().message.find("terrain's edge"), std::string::npos)
      << r.status.error().describe();
  EXPECT_EQ(r.status.error().field, "terrain.size_m");
}

}  // namespace
}  // namespace wheg::engine::test
