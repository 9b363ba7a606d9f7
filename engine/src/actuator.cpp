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
  pos_sp_rad_ = pos_rad;
  vel_ff_rad_s_ = 0.0;
  integrator_nm_ = 0.0;
}

void OdriveAxis::set_input(double pos_rad, double vel_ff_rad_s) {
  pos_sp_rad_ = pos_rad;
  vel_ff_rad_s_ = vel_ff_rad_s;
}

double OdriveAxis::update(double pos_rad, double vel_rad_s, double dt_s) {
  if (mode_ != AxisMode::closed_loop) {
    torque_nm_ = 0.0;
    return 0.0;
  }
  const double vel_sp = std::clamp(motor_.pos_gain_1_s * (pos_sp_rad_ - pos_rad) + vel_ff_rad_s_,
                                   -motor_.speed_max_rad_s, motor_.speed_max_rad_s);
  const double vel_err = vel_sp - vel_rad_s;
  const double wanted = motor_.vel_gain_nm_s * vel_err + integrator_nm_;
  torque_nm_ = std::clamp(wanted, -motor_.torque_max_nm, motor_.torque_max_nm);
  limited_ = torque_nm_ != wanted;
  if (limited_) {
    integrator_nm_ *= 0.99;
  } else {
    integrator_nm_ += motor_.vel_integrator_gain_nm * vel_err * dt_s;
  }
  return torque_nm_;
}

}  // namespace wheg::engine
