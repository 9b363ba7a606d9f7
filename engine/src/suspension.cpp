#include "suspension.hpp"

#include <wheg/core/rotation.hpp>

namespace wheg::engine::detail {
namespace {

// The drive box as a solid cube of this side (only its inertia depends on it).
constexpr double kDriveBoxSide_m = 0.05;
constexpr double kStopErp = 0.2;
constexpr double kStopCfm = 1e-6;

}  // namespace

SliderSuspension SliderSuspension::build(const ModelSetup& setup, dBodyID chassis,
                                         const WheelModule& module, const Vec3& d_world_m) {
  const Suspension& s = *module.suspension;
  SliderSuspension out;
  out.stiffness_n_m_ = s.stiffness_n_m;
  out.neutral_m_ = s.neutral_m;
  // The ERP/CFM spring: a row with CFM = 1 / (h k + c) and target rate -k x / (h k + c)
  // applies -k (x + h x') - c x', the spring at the step's end and the damper, implicitly:
  // stable for any k and c (the Webots sliders' 1000 N s/m on a 0.3 kg box is not, as an
  // explicit force, at 5 ms steps).
  out.spring_cfm_ = 1.0 / (setup.step_s * s.stiffness_n_m + s.damping_n_s_m);

  out.carriage_ = dBodyCreate(setup.world);
  dMass m;
  dMassSetBoxTotal(&m, module.drive_box_mass_kg, kDriveBoxSide_m, kDriveBoxSide_m, kDriveBoxSide_m);
  dBodySetMass(out.carriage_, &m);
  dBodySetPosition(out.carriage_, d_world_m[0], d_world_m[1], d_world_m[2]);
  const dQuaternion q{setup.q_world_chassis[0], setup.q_world_chassis[1], setup.q_world_chassis[2],
                      setup.q_world_chassis[3]};
  dBodySetQuaternion(out.carriage_, q);

  // Position 0 where the axis is set (the bump stop), positive when the carriage moves up
  // along the chassis' z.
  const Vec3 up = math::rotate(setup.q_world_chassis, {0.0, 0.0, 1.0});
  out.slider_ = dJointCreateSlider(setup.world, nullptr);
  dJointAttach(out.slider_, out.carriage_, chassis);
  dJointSetSliderAxis(out.slider_, up[0], up[1], up[2]);
  dJointSetSliderParam(out.slider_, dParamLoStop, -s.stroke_m);
  dJointSetSliderParam(out.slider_, dParamHiStop, s.bump_stop ? 0.0 : dInfinity);
  dJointSetSliderParam(out.slider_, dParamStopERP, kStopErp);
  dJointSetSliderParam(out.slider_, dParamStopCFM, kStopCfm);

  // ODE applies a linear motor's force at the midpoint between the bodies, so the pair adds
  // no couple, and its row measures the slider's own rate (not the chassis' turn).
  out.spring_ = dJointCreateLMotor(setup.world, nullptr);
  dJointAttach(out.spring_, out.carriage_, chassis);
  dJointSetLMotorNumAxes(out.spring_, 1);
  dJointSetLMotorAxis(out.spring_, 0, 2, up[0], up[1], up[2]);  // fixed in the chassis
  dJointSetLMotorParam(out.spring_, dParamFMax, dInfinity);
  dJointSetLMotorParam(out.spring_, dParamCFM, out.spring_cfm_);
  out.before_step();
  return out;
}

void SliderSuspension::before_step() const {
  // Spring force on the carriage along +z: -k (p + neutral), p the slider position.
  const double stretch_m = dJointGetSliderPosition(slider_) + neutral_m_;
  dJointSetLMotorParam(spring_, dParamVel, -stiffness_n_m_ * stretch_m * spring_cfm_);
}

double SliderSuspension::travel_m() const {
  return -dJointGetSliderPosition(slider_);
}

}  // namespace wheg::engine::detail
