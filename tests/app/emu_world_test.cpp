// `wheg odrive-emu --sim`: the emulator's axes drive the robot in the physics world in every
// control mode, through real CANSimple frames on an in-memory bus, time moved by hand.

#include "emu_world.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/robot/gearing.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::app {
namespace {

namespace hw = wheg::hardware;
using hw::Nanoseconds;
namespace cs = wheg::hardware::cansimple;
using namespace std::chrono_literals;

constexpr std::uint8_t kNode = 0x0A;  // the front-left outer axis of the default robot

struct SimBench {
  SimBench() : emu(hw::EmulatorConfig{}, t) {
    auto robot = default_robot_description();
    EXPECT_TRUE(robot.ok());
    engine::Scene flat;
    flat.name = "flat";
    auto made = EmuWorld::create(*robot, flat, std::nullopt);
    EXPECT_TRUE(made.ok()) << (made.ok() ? "" : made.error().describe());
    world = std::move(made).value();
    emu.set_plant(world.get());
    auto [h, d] = hw::MemoryBus::pair();
    host = std::move(h);
    device = std::move(d);
  }
  void send(std::uint8_t node, cs::Body body) {
    ASSERT_TRUE(host->send(cs::encode({node, std::move(body)}, emu.config().firmware)).ok());
  }
  // Feeds every axis (a host's setpoints would) so the world's motors stay on.
  void run_for(Nanoseconds dt) {
    const Nanoseconds end = t + dt;
    while (t < end) {
      t = std::min(end, t + 1ms);
      emu.step(*device, t);
      while (true) {  // the host reads and drops what the boards send
        auto r = host->receive(0ns);
        if (!r || !r->has_value()) break;
      }
    }
  }
  void close_all_loops() {
    for (const auto& a : emu.axes()) send(a.node_id, cs::SetAxisState{8});
    run_for(200ms);  // the robot settles on its legs, every motor holding
    ASSERT_TRUE(emu.all_in_state(cs::axis_state::closed_loop_control));
    ASSERT_TRUE(world->motors_on());
  }
  double pos_rev() const { return emu.axis(kNode)->pos_rev; }
  // Every axis in velocity mode at the motor rates that roll all four wheels forward (every
  // hub at one rate), scaled so that kNode turns at rate_rev_s: the robot rolls, no leg
  // fights the ground.
  void roll_at(double rate_rev_s, std::uint32_t input_mode) {
    auto robot = default_robot_description();
    std::array<double, kHubCount> hubs{};
    hubs.fill(1.0);
    const auto motor = kin::motor_turns_from_hubs(*robot, hubs);
    const double scale = rate_rev_s / motor[outer_hub(0)];
    for (std::size_t wheel = 0; wheel < kWheelCount; ++wheel) {
      const auto& w = robot->wheels[wheel];
      for (const auto& [axis, hub] :
           {std::pair{w.outer_axis, outer_hub(wheel)}, std::pair{w.inner_axis, inner_hub(wheel)}}) {
        const auto node = static_cast<std::uint8_t>(axis.node_id);
        send(node, cs::SetControllerMode{cs::control_mode::velocity, input_mode});
        send(node, cs::SetInputVel{static_cast<float>(scale * motor[hub]), 0.0f});
      }
    }
  }

  Nanoseconds t{0};
  std::unique_ptr<EmuWorld> world;
  std::unique_ptr<hw::CanBus> host;
  std::unique_ptr<hw::CanBus> device;
  hw::OdriveEmulator emu;
};

// The robot rolls on its legs: each foot strike loads the velocity loop, whose PI (ODrive's
// gains of the description, 0.0255 N m s/rad) lets the rate dip between strikes and catch up
// after (0.42 turn measured in the first second, the rate 0.3-0.6 turn/s). 20 % of the
// commanded travel bounds that; without the fix the axis moved 0.017 turn.
TEST(EmulatorSim, VelocityModeTurnsTheAxisAtTheCommandedRate) {
  SimBench b;
  b.close_all_loops();
  b.roll_at(0.5, cs::input_mode::passthrough);
  const double start = b.pos_rev();
  b.run_for(1s);
  const double moved = b.pos_rev() - start;
  std::printf("velocity mode 0.5 turn/s: %.4f turn in 1 s, rate %.4f turn/s\n", moved,
              b.emu.axis(kNode)->vel_rev_s);
  EXPECT_NEAR(moved, 0.5, 0.1);
  EXPECT_EQ(b.emu.axis(kNode)->state, cs::axis_state::closed_loop_control);
  EXPECT_EQ(b.emu.axis(kNode)->error, 0u);
  EXPECT_FALSE(b.world->error());
}

TEST(EmulatorSim, VelocityRampReachesTheRateAtTheRampRate) {
  SimBench b;
  b.close_all_loops();
  b.roll_at(0.5, cs::input_mode::vel_ramp);
  const double start = b.pos_rev();
  b.run_for(1s);  // 1 turn/s^2: 0.5 s of ramp (0.125 turn), then 0.5 s at 0.5 turn/s
  const double moved = b.pos_rev() - start;
  std::printf("vel_ramp 0.5 turn/s: %.4f turn in 1 s\n", moved);
  EXPECT_NEAR(moved, 0.375, 0.075);  // 20 %, as above
}

TEST(EmulatorSim, TorqueModeTurnsTheAxisInTheTorquesDirection) {
  for (const double torque_nm : {0.3, -0.3}) {
    SimBench b;
    b.close_all_loops();
    b.send(kNode, cs::SetControllerMode{cs::control_mode::torque, cs::input_mode::passthrough});
    b.send(kNode, cs::SetInputTorque{static_cast<float>(torque_nm)});
    const double start = b.pos_rev();
    b.run_for(500ms);
    const double moved = b.pos_rev() - start;
    std::printf("torque mode %+.3f N m: %+.4f turn in 0.5 s, torque %+.4f N m\n", torque_nm, moved,
                b.emu.axis(kNode)->torque_nm);
    EXPECT_GT(moved * torque_nm, 0.0);
    EXPECT_GT(std::abs(moved), 0.005);  // held in position mode it would not move
    EXPECT_NEAR(b.emu.axis(kNode)->torque_nm, torque_nm, 1e-6);  // a float on the wire  // reported as applied
    EXPECT_FALSE(b.world->error());
  }
}

TEST(EmulatorSim, PositionModeStillTracksAndTakesOverFromVelocityWithoutAJump) {
  SimBench b;
  b.close_all_loops();
  const double start = b.pos_rev();
  b.send(kNode, cs::SetInputPos::make(start + 0.25, 0.0, 0.0));
  b.run_for(1s);
  // One axis alone opens the leg against the ground: the PI holds it 0.016 turn short.
  EXPECT_NEAR(b.pos_rev(), start + 0.25, 0.03);
  // velocity for a while, then back to position: it holds where it got to
  b.send(kNode, cs::SetControllerMode{cs::control_mode::velocity, cs::input_mode::passthrough});
  b.send(kNode, cs::SetInputVel{0.5, 0.0});
  b.run_for(500ms);
  b.send(kNode, cs::SetInputVel{0.0, 0.0});
  b.run_for(100ms);
  b.send(kNode, cs::SetControllerMode{cs::control_mode::position, cs::input_mode::passthrough});
  const double there = b.pos_rev();
  b.run_for(500ms);
  EXPECT_NEAR(b.pos_rev(), there, 0.01);
  EXPECT_GT(there, start + 0.25 + 0.2);
}

TEST(EmulatorSim, TrapTrajReachesThePositionWithinItsLimits) {
  SimBench b;
  b.close_all_loops();
  b.send(kNode, cs::SetControllerMode{cs::control_mode::position, cs::input_mode::trap_traj});
  const double start = b.pos_rev();
  b.send(kNode, cs::SetInputPos::make(start + 1.0, 0.0, 0.0));
  double peak_vel = 0.0;
  for (int i = 0; i < 40; ++i) {  // 0.5 turn/s^2 both ways: 1 turn takes 2.83 s
    b.run_for(100ms);
    peak_vel = std::max(peak_vel, std::abs(b.emu.axis(kNode)->setpoint_vel_rev_s));
  }
  EXPECT_NEAR(b.pos_rev(), start + 1.0, 0.03);  // the leg's load, as above
  EXPECT_NEAR(peak_vel, std::sqrt(0.5), 0.05);  // a triangle: the cruise speed never reached
}

}  // namespace
}  // namespace wheg::app
