#pragma once
// The interactive simulation behind core's Session interface: a SimBackend and a
// controller driven by a ControlLoop on a thread of its own, paced to the wall clock
// (or as fast as it goes), taking commands from a mailbox and publishing one immutable
// Snapshot per tick. Requests that change the world run on the loop thread between ticks;
// the calling (network worker) thread waits for them.

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <functional>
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
#include <wheg/engine/scenario.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_backend.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

// The controllers the session may switch between, and how to make one (app/ wires the
// plugin registry in; engine/ never sees a plugin).
struct ControllerCatalog {
  std::vector<ControllerInfo> available;
  ControllerFactory create;
};

struct SimSessionConfig {
  RobotDescription robot;
  Scene scene;
  std::filesystem::path asset_dir;  // scenes by name
  std::filesystem::path data_dir;   // recordings
  std::string controller = "kuramoto";
  ControllerParams params;
  std::optional<Fidelity> fidelity;  // overrides the scene's preference
  double period_s = 0.02;            // control period (the paper's 50 Hz)
  double rate = 1.0;                 // 1 real time, 0 as fast as possible
  std::uint64_t seed = 1;
  DriveCommand initial_command{};  // v = w = 0
};

class SimSession final : public Session {
 public:
  // Builds the world and the controller; the loop starts with start().
  static Expected<std::unique_ptr<SimSession>> create(SimSessionConfig config,
                                                      ControllerCatalog catalog);
  ~SimSession() override;

  void start();
  // Stops the loop thread, idles the motors and closes any recording. Idempotent.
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

 private:
  explicit SimSession(SimSessionConfig config, ControllerCatalog catalog);

  // Everything the loop thread owns.
  struct Rig {
    Scene scene;
    std::unique_ptr<SimBackend> backend;
    std::unique_ptr<Controller> controller;
    std::unique_ptr<ControlLoop> loop;
  };

  Expected<Rig> build_rig(Scene scene, std::unique_ptr<Controller> controller,
                          std::optional<RobotStart> start) const;
  Status install_rig(Rig rig);                        // loop thread
  Status rebuild_scene(Scene scene, bool keep_pose);  // loop thread
  void run();
  void tick_once();
  void publish_snapshot();
  void refresh_scene_json();
  // Runs `task` on the loop thread between ticks and waits for it (directly when the loop
  // has not started).
  Status call(std::function<Status()> task);
  SessionStatus status_locked() const;

  SimSessionConfig config_;
  ControllerCatalog catalog_;

  DriveMailbox mailbox_;
  SnapshotSlot snapshot_;
  EventLog events_;

  // Loop-thread state (the controller's name and parameters are also read by controllers(),
  // so the loop thread writes them under mutex_).
  Rig rig_;
  std::string controller_name_;
  ControllerParams controller_params_;
  std::shared_ptr<const std::vector<std::string>> state_names_;
  SessionRecording recording_;  // the record op (loop thread; info() from any)
  std::uint64_t next_obstacle_ = 1;
  std::uint64_t steps_left_ = 0;
  bool deadman_stopped_ = false;
  std::vector<std::function<void()>> after_steps_;

  // Shared, under mutex_.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool paused_ = false;
  double rate_ = 1.0;
  double rtf_ = 0.0;
  TickTiming tick_timing_;  // its own lock; read by status()
  std::uint64_t scene_revision_ = 1;
  std::string scene_json_;
  std::string scene_name_;
  std::optional<std::string> fault_;

  // Under its own lock; a queued task wakes the loop (through mutex_, so it is not lost).
  LoopTasks tasks_{[this] {
    std::lock_guard lock(mutex_);
    wake_.notify_all();
  }};

  std::thread thread_;
};

}  // namespace wheg::engine
