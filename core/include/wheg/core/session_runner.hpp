#pragma once
// The one session runner for the simulation and the real robot, in the manner of
// ros2_control's controller_manager over any SystemInterface: it owns the loop thread and
// its pacing, the drive mailbox and deadman, the events, the snapshot, the loop tasks, the
// recording, the tick timing and controller switching. What the simulation and the robot
// mean by "reset", "pause" or a fault is their SessionBackend's business.
//
// Lifecycle: create -> start() (configure, activate, controller reset, thread) -> ticks ->
// a fault stops the backend and latches (events and status say why) -> sim reset
// (SessionBackend::reset, then the loop starts again) -> stop() (thread joined, motors
// idle, recording closed).
//
// Threads and locks. The loop thread owns the backend, the controller and the loop; other
// threads reach them only through run_on_loop() (LoopTasks). `mutex_` guards the fields
// marked "under mutex_"; DriveMailbox, SnapshotSlot, EventLog, LoopTasks, TickTiming and
// SessionRecording each lock only themselves and call nothing back under their lock. The
// one order: mutex_ first, then one of TickTiming, SessionRecording::info(),
// LoopTasks::pending() (the loop's wait predicate) or the SessionBackend's any-thread
// getters (scene_name, fault_reason), which must not call back into the runner; never
// mutex_ while holding one of them. SnapshotSlot, EventLog and DriveMailbox are never
// called under mutex_.

#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/controller_params.hpp>
#include <wheg/core/loop_tasks.hpp>
#include <wheg/core/session.hpp>
#include <wheg/core/session_recording.hpp>
#include <wheg/core/tick_timing.hpp>

namespace wheg {

// The controllers a session may switch between, and how to make one for its robot.
struct ControllerCatalog {
  std::vector<ControllerInfo> available;
  ControllerMaker create;
};

// What a SessionBackend may ask of the runner that drives it.
class SessionHost {
 public:
  virtual ~SessionHost() = default;
  // Any thread but the loop's: runs `task` on the loop thread between ticks and waits.
  virtual Status run_on_loop(std::function<Status()> task) = 0;
  // Loop thread: the backend's Backend object was replaced (a rebuilt world); start the
  // loop on it, with the current controller reset from the measured state. Tick number and
  // last command carry on.
  virtual Status restart_loop() = 0;
  // Loop thread: the last completed tick.
  virtual const TickRecord& last_tick() const = 0;
  // Any thread.
  virtual void publish(EventKind kind, std::string code, std::string source,
                       std::string message) = 0;
};

// How the robot under the session behaves where the simulation and the real one differ.
struct SessionPolicy {
  // Time is the wall clock's: `step` and a rate other than 1 are refused, and
  // Backend::advance() itself waits for the period (the runner does not pace).
  bool real_time_only = false;
  // `sim pause` idles every motor and latches a fault, instead of freezing time.
  bool pause_is_emergency_stop = false;
  // A deadman trip is a fault (every motor idle until `sim reset`), not just a stop.
  bool deadman_is_fault = false;
  // A fault holds until `sim reset`: resume and controller switches are refused meanwhile
  // (in the simulation a new controller starts the loop again).
  bool faults_latch = false;
  // What the fault event and status append to the cause.
  std::string stopped_note = "robot stopped; sim reset restarts";
};

// The simulation's or the robot's side of a session (the backend policy).
class SessionBackend {
 public:
  virtual ~SessionBackend() = default;
  virtual SessionPolicy policy() const = 0;
  // Called once by the runner before anything else.
  virtual void attach(SessionHost& host) { (void)host; }
  // The robot the loop drives (loop thread).
  virtual Backend& backend() = 0;
  // Loop thread, once, before the first tick (e.g. a real-time priority).
  virtual void on_loop_thread() {}

  // Any thread: the name shown as status().scene, the scene document and its revision.
  virtual std::string scene_name() const = 0;
  virtual std::string scene_json() const = 0;
  virtual std::uint64_t scene_revision() const = 0;

  // Loop thread: the robot's parts (and contacts) into a snapshot of `last`; `observed` is
  // set while faulted when the backend still reports the hubs (see idle()).
  virtual void describe(const TickRecord& last, const RobotState& state, Snapshot& snap) = 0;

  // Any thread: a fault the backend knows of and the loop may not have seen yet, or "".
  virtual std::string fault_reason() const { return {}; }
  // Any thread: every motor idle now and latched (policy().pause_is_emergency_stop, a
  // deadman fault).
  virtual void emergency_stop(std::string_view reason) { (void)reason; }
  // Loop thread, once per period while the loop is faulted: keep links alive and update
  // `state` with what the robot still reports. True when it waited out the period itself
  // and observed a tick; false to let the runner wait.
  virtual bool idle(double period_s, RobotState& state) {
    (void)period_s;
    (void)state;
    return false;
  }
  // Loop thread: `sim reset` with `seed`. The runner then starts the loop again.
  virtual Status reset(std::uint64_t seed) = 0;

  // The simulation's extension of the session, or null.
  virtual SimulationControl* simulation() { return nullptr; }
};

// What every session is told, simulated or real.
struct SessionSettings {
  std::filesystem::path data_dir = "wheg-data";  // recordings
  std::string controller = "kuramoto";
  ControllerParams params;
  double period_s = 0.02;  // control period (the paper's 50 Hz)
  double rate = 1.0;       // 1 real time, 0 as fast as possible (simulation only)
  std::uint64_t seed = 1;
  DriveCommand initial_command{};  // v = w = 0
};

struct SessionRunnerConfig {
  SessionSettings settings;
  // What the robot description says (robot/session_config.hpp fills these).
  std::string robot_name;
  DriveLimits limits;
  std::string robot_json;  // the description in use, as JSON
};

class SessionRunner final : public Session, private SessionHost {
 public:
  // Checks the configuration and makes the first controller; start() activates.
  static Expected<std::unique_ptr<SessionRunner>> create(SessionRunnerConfig config,
                                                         ControllerCatalog catalog,
                                                         std::unique_ptr<SessionBackend> backend);
  ~SessionRunner() override;
  SessionRunner(const SessionRunner&) = delete;
  SessionRunner& operator=(const SessionRunner&) = delete;

  // Starts the loop on the backend and then the loop thread. A failed start leaves the
  // session running and faulted (`sim reset` tries again); the error is returned.
  Status start();
  // Stops the loop thread, idles the motors and closes any recording. Idempotent.
  void stop();

  DriveLimits drive_limits() const override;
  Status drive(const DriveRequest& request) override;
  void stop_motion() override;
  std::shared_ptr<const Snapshot> latest() const override;
  EventBatch events_after(std::uint64_t after_seq, std::size_t max_count) const override;
  void publish_event(EventKind kind, std::string code, std::string source,
                     std::string message) override;
  SessionStatus status() const override;
  Expected<SessionStatus> sim(const SimAction& action) override;
  ControllerList controllers() const override;
  Expected<ControllerList> change_controller(const ControllerChange& change) override;
  std::string scene_json() const override;
  std::string robot_json() const override;
  Expected<RecordInfo> record(const RecordRequest& request) override;
  SimulationControl* simulation() override;

 private:
  SessionRunner(SessionRunnerConfig config, ControllerCatalog catalog,
                std::unique_ptr<SessionBackend> backend, std::unique_ptr<Controller> controller);

  // SessionHost
  Status run_on_loop(std::function<Status()> task) override;
  Status restart_loop() override;
  const TickRecord& last_tick() const override;
  void publish(EventKind kind, std::string code, std::string source, std::string message) override;

  void run();
  void tick_once();
  void note_fault();
  void publish_snapshot();
  void install_controller(std::unique_ptr<Controller> controller, std::string name,
                          ControllerParams params);
  Status reset_loop_thread(std::optional<std::uint64_t> seed);
  bool faulted_locked() const;
  SessionStatus status_locked() const;

  const SessionRunnerConfig config_;
  const SessionSettings& settings_ = config_.settings;
  const ControllerCatalog catalog_;
  std::unique_ptr<SessionBackend> backend_;
  const SessionPolicy policy_;

  DriveMailbox mailbox_;
  SnapshotSlot snapshot_;
  EventLog events_;

  // Loop-thread state.
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<ControlLoop> loop_;
  std::shared_ptr<const std::vector<std::string>> state_names_;
  SessionRecording recording_;  // apply/write on the loop thread; info() from any
  std::uint64_t seed_ = 1;
  std::uint64_t steps_left_ = 0;
  std::vector<std::function<void()>> after_steps_;
  std::uint64_t idle_ticks_ = 0;          // periods observed while faulted
  std::optional<RobotState> idle_state_;  // while faulted: what the robot still reports
  bool deadman_stopped_ = false;
  bool fault_reported_ = false;

  // Under mutex_.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool paused_ = false;
  double rate_ = 1.0;
  double rtf_ = 0.0;
  std::string controller_name_;
  ControllerParams controller_params_;
  std::optional<std::string> fault_;
  TickTiming tick_timing_;  // its own lock

  // Its own lock; a queued task wakes the loop (through mutex_, so it is not lost).
  LoopTasks tasks_{[this] {
    std::lock_guard lock(mutex_);
    wake_.notify_all();
  }};

  std::thread thread_;
};

}  // namespace wheg
