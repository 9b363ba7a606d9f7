#include "emu_world.hpp"

#include <numbers>

#include <wheg/hardware/cansimple.hpp>
#include <wheg/robot/gearing.hpp>

namespace wheg::app {

EmuWorld::EmuWorld(RobotDescription robot, engine::Scene scene, engine::SimOptions options)
    : robot_(robot), backend_(std::move(robot), std::move(scene), options) {
  axis_of_hub_.fill(-1);
}

Expected<std::unique_ptr<EmuWorld>> EmuWorld::create(RobotDescription robot, engine::Scene scene,
                                                     std::optional<engine::Fidelity> fidelity) {
  engine::SimOptions options;
  options.world.fidelity =
      fidelity.value_or(scene.fidelity.value_or(engine::Fidelity::articulated));
  options.record_poses = false;
  std::unique_ptr<EmuWorld> world(new EmuWorld(std::move(robot), std::move(scene), options));
  if (auto s = world->backend_.configure(); !s) return Error{s.error().message, "--sim"};
  world->step_s_ = world->backend_.world()->step_s();
  return world;
}

void EmuWorld::map_axes(std::span<hardware::EmulatedAxis> axes) {
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const std::array<int, 2> ids{robot_.wheels[w].outer_axis.node_id,
                                 robot_.wheels[w].inner_axis.node_id};
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t hub = k == 0 ? outer_hub(w) : inner_hub(w);
      axis_of_hub_[hub] = -1;
      for (std::size_t i = 0; i < axes.size(); ++i) {
        if (axes[i].node_id == (ids[k] & 0x3F)) axis_of_hub_[hub] = static_cast<int>(i);
      }
    }
  }
}

void EmuWorld::report(std::span<hardware::EmulatedAxis> axes) const {
  std::array<double, kHubCount> pos{};
  std::array<double, kHubCount> vel{};
  const auto& hubs = backend_.world()->hubs();
  for (std::size_t i = 0; i < kHubCount; ++i) {
    pos[i] = hubs[i].pos_rad;
    vel[i] = hubs[i].vel_rad_s;
  }
  const auto pos_rev = kin::motor_turns_from_hubs(robot_, pos);
  const auto vel_rev_s = kin::motor_turns_from_hubs(robot_, vel);
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    if (axis_of_hub_[hub] < 0) continue;
    auto& a = axes[static_cast<std::size_t>(axis_of_hub_[hub])];
    a.pos_rev = pos_rev[hub];
    a.vel_rev_s = vel_rev_s[hub];
    // The world's actuator produced the torque: Get_Iq reports it.
    if (motors_on_) a.torque_nm = backend_.axes()[hub].torque_nm();
  }
}

void EmuWorld::attach(std::span<hardware::EmulatedAxis> axes) {
  map_axes(axes);
  report(axes);  // the encoders start where the world put the hubs
}

engine::AxisSetpoint EmuWorld::setpoint_of(const hardware::EmulatedAxis& a) {
  namespace cm = hardware::cansimple::control_mode;
  constexpr double kRadPerRev = 2.0 * std::numbers::pi;
  engine::AxisSetpoint sp;
  sp.mode = a.control_mode == cm::torque     ? engine::ControlMode::torque
            : a.control_mode == cm::velocity ? engine::ControlMode::velocity
                                             : engine::ControlMode::position;
  // The world's motor angle is the emulator's motor turn in radians (gearing.hpp and
  // Drivetrain share the direction signs), so the torque carries over as it is.
  sp.pos_rad = kRadPerRev * a.setpoint_pos_rev;
  sp.vel_rad_s = kRadPerRev * a.setpoint_vel_rev_s;
  sp.torque_nm = a.setpoint_torque_nm;
  return sp;
}

void EmuWorld::physics_step(std::span<hardware::EmulatedAxis> axes) {
  bool all_closed = true;
  std::array<engine::AxisSetpoint, kHubCount> setpoints{};
  for (std::size_t hub = 0; hub < kHubCount; ++hub) {
    if (axis_of_hub_[hub] < 0) {
      all_closed = false;
      continue;
    }
    const auto& a = axes[static_cast<std::size_t>(axis_of_hub_[hub])];
    if (a.state != hardware::cansimple::axis_state::closed_loop_control) all_closed = false;
    setpoints[hub] = setpoint_of(a);
  }
  if (all_closed && !motors_on_) {
    (void)backend_.activate();  // closed loop on every motor, holding the measured hubs
    motors_on_ = true;
  } else if (!all_closed && motors_on_) {
    backend_.stop();
    motors_on_ = false;
  }
  // Until the host first closes the loops the robot is held where the scene put it (as
  // by hand on the bench); from then on the world runs, idle motors and all.
  if (motors_on_) started_ = true;
  if (!started_) return;
  if (motors_on_) (void)backend_.write_setpoints(setpoints);
  if (auto s = backend_.advance(step_s_); !s) {
    error_ = s.error();
    backend_.stop();
    motors_on_ = false;
  }
}

void EmuWorld::step(std::span<hardware::EmulatedAxis> axes, double dt_s) {
  pending_s_ += dt_s;
  // The emulator's steps may be partial (it advances to "now"); the world takes whole ones.
  while (!error_ && pending_s_ >= step_s_ * (1.0 - 1e-9)) {
    pending_s_ -= step_s_;
    physics_step(axes);
  }
  report(axes);  // the motor model's own motion is overwritten by the world's
}

double EmuWorld::time_s() const {
  return backend_.world()->time_s();
}

BodyPose EmuWorld::chassis_pose() const {
  return backend_.world()->chassis_pose();
}

}  // namespace wheg::app
