#pragma once
// The robot, simulated or real, as the control loop sees it (ros2_control's
// SystemInterface lifecycle: configure -> activate -> read/write cycles -> stop).

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>

namespace wheg {

class Backend {
 public:
  virtual ~Backend() = default;

  virtual Status configure() = 0;
  virtual Status activate() = 0;

  // Measured state at the start of a tick.
  virtual Status read(RobotState& state) = 0;
  // Targets for the coming tick.
  virtual Status write(const HubTargets& targets) = 0;
  // Let dt_s of time pass: steps the physics, or waits for the next tick on hardware.
  virtual Status advance(double dt_s) = 0;

  // Motors to idle. Always safe to call, in any state, more than once.
  virtual void stop() noexcept = 0;
};

}  // namespace wheg
