#pragma once
// The fixed-rate cycle read -> update -> write -> advance that every driver (server,
// scenario runner, hardware bridge) runs. It owns no threads and no clock: the caller
// decides when to call tick(), so the same loop runs faster than real time or paced.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <wheg/core/backend.hpp>
#include <wheg/core/controller.hpp>

namespace wheg {

// Why the loop stopped the robot.
struct LoopFault {
  double t_s = 0.0;
  std::string source;  // "backend.read", "controller.update", ...
  std::string message;
};

// Everything a tick produced; copied out for telemetry, recording and metrics.
struct TickRecord {
  std::uint64_t seq = 0;
  RobotState state{};
  DriveCommand command{};
  HubTargets targets{};
};

class ControlLoop {
 public:
  // Both must outlive the loop (or the next start_on / switch_controller).
  ControlLoop(Backend& backend, Controller& controller, double period_s);

  double period_s() const { return period_s_; }
  bool faulted() const { return fault_.has_value(); }
  const std::optional<LoopFault>& fault() const { return fault_; }
  const TickRecord& last() const { return last_; }

  // configure + activate the backend, then reset the controller from the measured state.
  // The tick number and the last command carry on from before (a restart is not a new
  // session).
  Status start(std::uint64_t seed);
  // The same on another backend (a simulated world rebuilt around the robot).
  Status start_on(Backend& backend, std::uint64_t seed);
  // Resets the controller from the measured state of a backend that is already active
  // (a controller switch mid-run): the backend's lifecycle is left alone.
  Status resume(std::uint64_t seed);
  // Hands the loop to another controller (which must outlive the loop or the next switch)
  // and resumes: tick number and last command carry on.
  Status switch_controller(Controller& controller, std::uint64_t seed);

  // One cycle. On any failure the backend is stopped, the fault is kept, and every later
  // tick returns the same error until start() is called again.
  Status tick(const DriveCommand& command);

  void stop() noexcept { backend_->stop(); }

 private:
  Status fail(std::string source, const Error& error);

  Backend* backend_;
  Controller* controller_;
  double period_s_;
  std::uint64_t seq_ = 0;
  TickRecord last_{};
  std::optional<LoopFault> fault_;
};

}  // namespace wheg
