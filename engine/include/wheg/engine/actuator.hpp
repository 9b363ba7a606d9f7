#pragma once
// One ODrive axis as its firmware runs it (0.5.x, after the input stage): the cascade
// position loop -> velocity loop (PI) -> torque limit, all on the motor side, entered at the
// stage the control mode names (ODrive's Controller::update):
//   position: vel_sp = clamp(pos_gain (pos_sp - pos) + vel_ff, +/- speed_max)
//   velocity: vel_sp = clamp(vel_sp_in, +/- speed_max)
//   both:     torque = clamp(vel_gain (vel_sp - vel) + integrator + torque_ff, +/- torque_max)
//   torque:   torque = clamp(torque_in, +/- torque_max), then, as enable_torque_mode_vel_limit
//             (on by default), within vel_gain (+/- speed_max - vel) so it never overspeeds.
// The integrator grows by vel_integrator_gain (vel_sp - vel) dt while the torque is not
// limited and decays by 1 % a step while it is (the firmware's anti-windup).

#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

enum class AxisMode { idle = 0, closed_loop = 1 };
// ODrive's ControlMode numbers (Set_Controller_Mode).
enum class ControlMode { torque = 1, velocity = 2, position = 3 };

// The controller's setpoints as the input stage leaves them, motor side.
struct AxisSetpoint {
  ControlMode mode = ControlMode::position;
  double pos_rad = 0.0;
  double vel_rad_s = 0.0;  // the velocity setpoint, or the feed-forward in position mode
  double torque_nm = 0.0;  // the torque setpoint, or the feed-forward in the other modes
  bool operator==(const AxisSetpoint&) const = default;
};

class OdriveAxis {
 public:
  explicit OdriveAxis(const MotorModel& motor) : motor_(motor) {}

  // No torque until enabled again.
  void idle();
  // Closed loop, holding `pos_rad` (the measured position) until an input arrives.
  void enable(double pos_rad);
  // Set_Input_Pos: position [rad] and rate feed-forward [rad/s], motor side.
  void set_input(double pos_rad, double vel_ff_rad_s);
  // Any control mode and its setpoints (a firmware model upstream did the input stage).
  void set_setpoint(const AxisSetpoint& setpoint) { sp_ = setpoint; }

  // One control step with the measured motor angle and rate; returns the torque [N m].
  double update(double pos_rad, double vel_rad_s, double dt_s);

  AxisMode mode() const { return mode_; }
  double torque_nm() const { return torque_nm_; }
  double integrator_nm() const { return integrator_nm_; }
  bool torque_limited() const { return limited_; }
  double pos_setpoint_rad() const { return sp_.pos_rad; }
  const AxisSetpoint& setpoint() const { return sp_; }

 private:
  double velocity_loop(double vel_sp_rad_s, double vel_rad_s, double dt_s);
  double limited_torque(double torque_nm, double vel_rad_s);

  MotorModel motor_;
  AxisMode mode_ = AxisMode::idle;
  AxisSetpoint sp_{};
  double integrator_nm_ = 0.0;
  double torque_nm_ = 0.0;
  bool limited_ = false;
};

}  // namespace wheg::engine
