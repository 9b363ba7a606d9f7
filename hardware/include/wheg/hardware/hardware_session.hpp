#pragma once
// The real robot as a session (what `wheg serve --backend odrive` serves): core's
// SessionRunner over the robot's SessionBackend, a HardwareBackend whose advance() paces
// the loop at the control period on the injected clock.
//
// What the robot's backend policy says (docs/hardware.md, "wheg serve --backend odrive"):
//  - any fault (heartbeat or estimate lost, an axis error, a bus error, a controller fault,
//    the deadman, the operator's stop) idles all eight axes and publishes one `fault` event
//    naming the cause; `status()` carries it until `sim reset`, which clears the fault and
//    activates the axes again (nothing re-activates by itself);
//  - `sim pause` is the emergency stop: every axis IDLE at once, latched as a fault;
//    `resume` is refused while faulted, `step` is refused, `rate` accepts 1 only;
//  - there is no SimulationControl (no scenes, no obstacles); record writes the same CSV as
//    in the simulation, a row per tick the loop runs;
//  - scene_json is flat ground plus the robot's parts; the chassis stands at its nominal
//    pose (not measured), hubs and arcs follow the encoders (robot_parts.hpp); while
//    faulted, telemetry goes on from what the boards still report.

#include <filesystem>
#include <memory>
#include <string>

#include <wheg/core/session_runner.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

struct HardwareSessionConfig {
  RobotDescription robot;
  std::string bus_name;  // "slcan:/dev/ttyACM0": shown as the session's scene
  HardwareConfig hardware{};
  int realtime_priority = 0;  // SCHED_FIFO priority of the loop thread; 0: normal
  SessionSettings session;    // controller, period, seed, recordings (rate is always 1)
};

// `bus` and `clock` must outlive the session. Builds the controller and configures the
// backend; start() activates the axes (waiting for them, at most the backend's activate
// timeouts) and starts the loop thread. A failed activation leaves the session running and
// faulted (`sim reset` tries again); start() returns the error for the caller to report.
Expected<std::unique_ptr<SessionRunner>> make_hardware_session(HardwareSessionConfig config,
                                                               ControllerCatalog catalog,
                                                               CanBus& bus, Clock& clock);

}  // namespace wheg::hardware
