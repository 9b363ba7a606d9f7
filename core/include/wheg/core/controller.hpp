#pragma once
// What the control loop needs of a controller. Implemented by the plugin host in
// controllers/ (which wraps a plugin's C table); the loop never sees a plugin directly.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <wheg/core/controller_params.hpp>
#include <wheg/core/drive_command.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>

namespace wheg {

struct ControllerInput {
  double dt_s = 0.02;
  DriveCommand command{};
  RobotState state{};
};

class Controller {
 public:
  virtual ~Controller() = default;

  virtual std::string_view name() const = 0;

  // Back to the initial state; `seed` draws the initial oscillator phases.
  virtual Status reset(std::uint64_t seed, const RobotState& state) = 0;

  // One tick. Must not allocate or block on success. A failed Status (a refused command,
  // a plugin fault, a non-finite target) makes the loop stop the robot.
  virtual Status update(const ControllerInput& input, HubTargets& targets) = 0;

  // Changes parameters on the running controller, keeping its state (oscillator phases):
  // `params` names every parameter, already validated against the schema. A controller
  // that cannot returns an Error with code "unsupported"; the caller then makes a new one.
  virtual Status set_params(const ControllerParams& /*params*/) {
    return Error{"this controller cannot change parameters while running", "params",
                 "unsupported"};
  }

  // Internal state for telemetry and logs (phases, amplitudes, frequencies): the names are
  // fixed after construction, the values change every tick.
  virtual std::span<const std::string> state_names() const = 0;
  virtual std::span<const double> state_values() const = 0;
};

}  // namespace wheg
