#pragma once
// `wheg odrive-emu --sim SCENE`: the emulated motors move the robot in the engine's physics
// world, so that the hardware path (HardwareBackend over a real bus) runs end to end. Each
// emulator motor step hands every axis's control mode and its setpoints after the firmware's
// input stage (position, velocity or torque; motor turns -> motor radians) to the world's
// ODrive actuator model (engine::OdriveAxis: position -> velocity -> torque cascade entered at
// the mode's stage), steps the world, and reports the measured hub angles back as the axes'
// encoder positions and rates (and the actuator's torque as the axes' torque and Iq). The world
// waits (the robot held at the scene's start) until the host first puts every axis in closed loop.
// An axis that leaves closed loop idles every motor of the world (the robot sags as it would).

#include <array>
#include <memory>
#include <optional>
#include <span>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_backend.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::app {

class EmuWorld final : public hardware::AxisPlant {
 public:
  // Builds the world (the robot at the scene's start, motors idle).
  static Expected<std::unique_ptr<EmuWorld>> create(RobotDescription robot, engine::Scene scene,
                                                    std::optional<engine::Fidelity> fidelity);

  void attach(std::span<hardware::EmulatedAxis> axes) override;
  void step(std::span<hardware::EmulatedAxis> axes, double dt_s) override;

  double time_s() const;
  BodyPose chassis_pose() const;
  bool motors_on() const { return motors_on_; }
  // What broke the physics (a blow-up), if anything; the world then stays where it was.
  const std::optional<Error>& error() const { return error_; }

 private:
  EmuWorld(RobotDescription robot, engine::Scene scene, engine::SimOptions options);
  // Index into the emulator's axes for each hub, -1 when no axis has the hub's node id.
  void map_axes(std::span<hardware::EmulatedAxis> axes);
  void report(std::span<hardware::EmulatedAxis> axes) const;
  void physics_step(std::span<hardware::EmulatedAxis> axes);
  static engine::AxisSetpoint setpoint_of(const hardware::EmulatedAxis& a);

  RobotDescription robot_;
  engine::SimBackend backend_;
  std::array<int, kHubCount> axis_of_hub_{};
  double step_s_ = 0.001;
  double pending_s_ = 0.0;
  bool motors_on_ = false;
  bool started_ = false;  // the world runs once the motors have first been on
  std::optional<Error> error_;
};

}  // namespace wheg::app
