#pragma once
// A wheel module's sprung slider (docs/robots.md, `suspension`), shared by both fidelities:
// a carriage body (the drive box) on an ODE slider joint along the chassis' z, the stroke's
// ends as the joint's stops, and the spring-damper as one implicit row on the same axis.
// The outer hub is then hinged (or bushed) to the carriage instead of the chassis.

#include <ode/ode.h>

#include <wheg/robot/robot_description.hpp>

#include "robot_model.hpp"

namespace wheg::engine::detail {

class SliderSuspension {
 public:
  // The carriage at the wheel centre `d_world_m`, at the top of the stroke (the bump stop),
  // turned as the chassis.
  static SliderSuspension build(const ModelSetup& setup, dBodyID chassis, const WheelModule& module,
                                const Vec3& d_world_m);

  dBodyID carriage() const { return carriage_; }
  // Before each step: the spring's pull for the coming step, from the slider's position now.
  void before_step() const;
  // Below the bump stop [m], >= 0 within the stroke.
  double travel_m() const;

 private:
  dBodyID carriage_ = nullptr;
  dJointID slider_ = nullptr;
  dJointID spring_ = nullptr;  // a one-axis linear motor row on the slider's axis
  double stiffness_n_m_ = 0.0;
  double neutral_m_ = 0.0;
  double spring_cfm_ = 0.0;  // 1 / (h k + c)
};

}  // namespace wheg::engine::detail
