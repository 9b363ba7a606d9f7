#include <algorithm>
#include <cmath>

#include <wheg/engine/actuator.hpp>

namespace wheg::engine {

void OdriveAxis::idle() {
  mode_ = AxisMode::idle;
  integrator_nm_ = 0.0;
  torque_nm_ = 0.0;
  limited_ = false;
}

void OdriveAxis::enable(double pos_rad) {
  mode_ = AxisMode::closed_loop;
  sp_ = AxisSetpoint{ControlMode::position, pos_rad, 0.0, 0.0};
  integrator_nm_ = 0.0;
}

void OdriveAxis::set_input(double pos_rad, double vel_ff_rad_s) {
  sp_ = AxisSetpoint{ControlMode::position, pos_rad, vel_ff_rad_s, 0.0};
}

double OdriveAxis::velocity_loop(double vel_sp_rad_s, double vel_rad_s, double dt_s) {
  const double vel_sp = std::clamp(vel_sp_rad_s, -motor_.speed_max_rad_s, motor_.speed_max_rad_s);
  const double vel_err = vel_sp - vel_rad_s;
  const double wanted = motor_.vel_gain_nm_s * vel_err + integrator_nm_ + sp_.torque_nm;
  const double torque = std::clamp(wanted, -motor_.torque_max_nm, motor_.torque_max_nm);
  limited_ = torque != wanted;
  if (limited_) {
    integrator_nm_ *= 0.99;
  } else {
    integrator_nm_ += motor_.vel_integrator_gain_nm * vel_err * dt_s;
  }
  return torque;
}

double OdriveAxis::limited_torque(double torque_nm, double vel_rad_s) {
  double torque = std::clamp(torque_nm, -motor_.torque_max_nm, motor_.torque_max_nm);
  const double max_nm = motor_.vel_gain_nm_s * (motor_.speed_max_rad_s - vel_rad_s);
  const double min_nm = motor_.vel_gain_nm_s * (-motor_.speed_max_rad_s - vel_rad_s);
  torque = std::clamp(torque, std::min(min_nm, max_nm), std::max(min_nm, max_nm));
  limited_ = torque != torque_nm;
  return torque;
}

double OdriveAxis::update(double pos_rad, double vel_rad_s, double dt_s) {
  if (mode_ != AxisMode::closed_loop) {
    torque_nm_ = 0.0;
    return 0.0;
  }
  switch (sp_.mode) {
    case ControlMode::position:
      torque_nm_ = velocity_loop(motor_.pos_gain_1_s * (sp_.pos_rad - pos_rad) + sp_.vel_rad_s,
                                 vel_rad_s, dt_s);
      break;
    case ControlMode::velocity:
      torque_nm_ = velocity_loop(sp_.vel_rad_s, vel_rad_s, dt_s);
      break;
    case ControlMode::torque:
      integrator_nm_ = 0.0;
      torque_nm_ = limited_torque(sp_.torque_nm, vel_rad_s);
      break;
  }
  return torque_nm_;
}

}  // namespace wheg::engine
