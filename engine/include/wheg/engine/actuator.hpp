#pragma once
// One ODrive axis as its firmware runs it (0.5.x, position control, passthrough input):
// position loop -> velocity loop (PI) -> torque limit, all on the motor side.
//   vel_sp = clamp(pos_gain (pos_sp - pos) + vel_ff, +/- speed_max)
//   torque = clamp(vel_gain (vel_sp - vel) + integrator, +/- torque_max)
// The integrator grows by vel_integrator_gain (vel_sp - vel) dt while the torque is not
// limited and decays by 1 % a step while it is (the firmware's anti-windup).

#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

enum class AxisMode { idle = 0, closed_loop = 1 };

class OdriveAxis {
 public:
  explicit OdriveAxis(const MotorModel& motor) : motor_(motor) {}

  // No torque until enabled again.
  void idle();
  // Closed loop, holding `pos_rad` (the measured position) until an input arrives.
  void enable(double pos_rad);
  // Set_Input_Pos: position [rad] and rate feed-forward [rad/s], motor side.
  void set_input(double pos_rad, double vel_ff_rad_s);

  // One control step with the measured motor angle and rate; returns the torque [N m].
  double update(double pos_rad, double vel_rad_s, double dt_s);

  AxisMode mode() const { return mode_; }
  double torque_nm() const { return torque_nm_; }
  double integrator_nm() const { return integrator_nm_; }
  bool torque_limited() const { return limited_; }
  double pos_setpoint_rad() const { return pos_sp_rad_; }

 private:
  MotorModel motor_;
  AxisMode mode_ = AxisMode::idle;
  double pos_sp_rad_ = 0.0;
  double vel_ff_rad_s_ = 0.0;
  double integrator_nm_ = 0.0;
  double torque_nm_ = 0.0;
  bool limited_ = false;
};

}  // namespace wheg::engine
