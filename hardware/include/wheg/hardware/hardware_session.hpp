#pragma once
// The real robot behind core's Session interface (what `wheg serve --backend odrive` serves):
// a HardwareBackend and a controller driven by a ControlLoop on a thread of its own, paced
// at the control period by the backend's advance() on the injected clock, taking commands
// from a DriveMailbox (deadman) and publishing one Snapshot per tick.
//
// What differs from the simulation (docs/hardware.md, "wheg serve --backend odrive"):
//  - any fault (heartbeat or estimate lost, an axis error, a bus error, a controller fault,
//    the operator's stop) idles all eight axes and publishes one `fault` event naming the
//    cause; `status()` carries it until `sim reset`, which clears the fault and activates the
//    axes again (nothing re-activates by itself);
//  - `sim pause` is the emergency stop: every axis IDLE at once, latched as a fault;
//    `resume` is refused while faulted, `step` is refused, `rate` accepts 1 only;
//  - scene ops (load_scene, spawn, remove) are refused, naming the op; record writes the
//    same CSV as in the simulation (session_recording.hpp), a row per tick the loop runs;
//  - scene_json is flat ground plus the robot's parts; the chassis stands at its nominal
//    pose (not measured), hubs and arcs follow the encoders (robot_parts.hpp).

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/loop_tasks.hpp>
#include <wheg/core/session.hpp>
#include <wheg/core/session_recording.hpp>
#include <wheg/core/tick_timing.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/hardware/robot_parts.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

using ControllerParams = std::map<std::string, double, std::less<>>;

// Creates a controller by name for a robot (app/ wires the plugin registry in; hardware/
// never sees a plugin). The same signature as the engine's, so one lambda serves both.
using ControllerFactory = std::function<Expected<std::unique_ptr<Controller>>(
    const std::string& name, const ControllerParams& params, const RobotDescription& robot)>;

struct ControllerCatalog {
  std::vector<ControllerInfo> available;
  ControllerFactory create;
};

struct HardwareSessionConfig {
  RobotDescription robot;
  std::string bus_name;  // "slcan:/dev/ttyACM0": shown as the session's scene
  std::filesystem::path data_dir = "wheg-data";  // recordings
  std::string controller = "kuramoto";
  ControllerParams params;
  double period_s = 0.02;  // the paper's 50 Hz
  std::uint64_t seed = 1;
  DriveCommand initial_command{};
  HardwareConfig hardware{};
  int realtime_priority = 0;  // SCHED_FIFO priority of the loop thread; 0: normal
};

class HardwareSession final : public Session {
 public:
  // `bus` and `clock` must outlive the session. Builds the controller and the backend; the
  // axes are activated by start().
  static Expected<std::unique_ptr<HardwareSession>> create(HardwareSessionConfig config,
                                                           ControllerCatalog catalog, CanBus& bus,
                                                           Clock& clock);
  ~HardwareSession() override;
  HardwareSession(const HardwareSession&) = delete;
  HardwareSession& operator=(const HardwareSession&) = delete;

  // Activates the axes (waits for them, at most the backend's activate timeouts) and starts
  // the loop thread. A failed activation leaves the session running and faulted (`sim
  // reset` tries again); the error is returned for the caller to report.
  Status start();
  // Stops the loop thread and idles every axis. Idempotent.
  void stop();

  DriveLimits drive_limits() const override;
  Status drive(const DriveRequest& request) override;
  std::shared_ptr<const Snapshot> latest() const override;
  EventBatch events_after(std::uint64_t after_seq, std::size_t max_count) const override;
  void publish_event(EventKind kind, std::string source, std::string message) override;
  SessionStatus status() const override;

  Expected<SessionStatus> sim(const SimAction& action) override;
  ControllerList controllers() const override;
  Expected<ControllerList> change_controller(const ControllerChange& change) override;
  std::vector<std::string> scenes() const override;
  Status load_scene(const SceneSource& source) override;
  Expected<std::string> spawn(const wheg::ObstacleSpec& spec) override;
  Status remove(std::string_view obstacle_id) override;
  std::string scene_json() const override;
  std::string robot_json() const override;
  Expected<RecordInfo> record(const RecordRequest& request) override;

  // Any thread: idles every axis now and latches the fault (the e-stop path of `sim pause`).
  void emergency_stop(std::string_view reason);

 private:
  HardwareSession(HardwareSessionConfig config, ControllerCatalog catalog, RobotParts parts,
                  CanBus& bus, Clock& clock);

  // Loop thread (or the caller before the thread starts).
  Status activate(std::unique_ptr<Controller> controller);
  void tick_once();
  void note_fault();
  void publish_snapshot();
  void run();
  // Runs `task` on the loop thread between ticks and waits for it.
  Status call(std::function<Status()> task);
  bool faulted_locked() const;
  SessionStatus status_locked() const;

  HardwareSessionConfig config_;
  ControllerCatalog catalog_;
  RobotParts parts_;
  Clock& clock_;
  HardwareBackend backend_;

  DriveMailbox mailbox_;
  SnapshotSlot snapshot_;
  EventLog events_;
  std::string scene_json_;  // fixed: the parts' shapes do not change

  // Loop-thread state.
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<ControlLoop> loop_;
  std::shared_ptr<const std::vector<std::string>> state_names_;
  std::vector<PartPose> part_poses_;
  bool deadman_stopped_ = false;
  bool fault_reported_ = false;
  std::optional<RobotState> idle_state_;  // while faulted: what the boards still report
  std::uint64_t idle_ticks_ = 0;          // loop ticks since the fault
  Nanoseconds window_start_{0};
  std::uint64_t window_ticks_ = 0;

  // Shared, under mutex_.
  mutable std::mutex mutex_;
  bool stopping_ = false;
  bool paused_ = false;
  double rtf_ = 0.0;
  TickTiming tick_timing_;      // its own lock; read by status()
  SessionRecording recording_;  // the record op (loop thread; info() from any)
  std::string controller_name_;
  ControllerParams controller_params_;
  std::optional<std::string> fault_;

  LoopTasks tasks_;  // the loop never sleeps on them: it ticks at the bus's pace

  std::thread thread_;
};

}  // namespace wheg::hardware
