#pragma once
// A test double of the engine's session: a loop thread at a fixed period that integrates a
// unicycle from the drive command and publishes snapshots, with scripted controllers,
// scenes, obstacles and recording. It uses the same core helpers (DriveMailbox, SnapshotSlot,
// EventLog) that the engine's session uses, so the deadman and the fan-out are the real ones.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <wheg/core/session.hpp>

namespace wheg::net::testing {

struct FakeSessionOptions {
  double period_s = 0.02;  // 50 Hz, as the paper
  std::size_t parts = 49;  // chassis, 8 hubs, 20 arcs, 20 links
  std::size_t contacts = 4;
  bool run_loop = true;                           // false: tick only through tick_once()
  std::chrono::milliseconds slow_op_delay{0};     // load_scene takes this long
  std::chrono::milliseconds scene_json_delay{0};  // scene_json (get scene) takes this long
};

class FakeSession final : public Session, public SimulationControl {
 public:
  explicit FakeSession(FakeSessionOptions options = {});
  ~FakeSession() override;
  FakeSession(const FakeSession&) = delete;
  FakeSession& operator=(const FakeSession&) = delete;

  // Session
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
  // SimulationControl
  std::vector<std::string> scenes() const override;
  Status load_scene(const SceneSource& source) override;
  Expected<std::string> spawn(const ObstacleSpec& spec) override;
  Status remove(std::string_view obstacle_id) override;
  std::string scene_json() const override;
  std::string robot_json() const override;
  Expected<RecordInfo> record(const RecordRequest& request) override;
  SimulationControl* simulation() override { return this; }

  // Test hooks.
  void tick_once();  // one loop tick (when run_loop is false)
  std::uint64_t ticks() const { return ticks_.load(); }
  std::vector<DriveRequest> drives() const;  // every drive() received, in order
  std::string last_inline_scene() const;
  // Called inside drive(), on the network thread, with the request.
  void set_drive_hook(std::function<void(const DriveRequest&)> hook);
  void throw_on_status(bool on) { throw_on_status_ = on; }
  // Wait until the loop applied a command equal to `command` (or the timeout passes).
  bool wait_applied(const DriveCommand& command, std::chrono::milliseconds timeout) const;

 private:
  void loop();
  void tick_locked(SteadyTime now);  // with mutex_ held
  void publish_locked();

  const FakeSessionOptions options_;
  DriveMailbox mailbox_;
  SnapshotSlot slot_;
  EventLog events_{64};

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool paused_ = false;
  std::uint32_t steps_pending_ = 0;
  double rate_ = 1.0;
  std::uint64_t seed_ = 1;
  std::uint64_t seq_ = 0;
  double t_s_ = 0.0;
  double x_m_ = 0.0, y_m_ = 0.0, yaw_rad_ = 0.0;
  std::array<double, kHubCount> hub_pos_{};
  DriveCommand applied_{};
  bool deadman_ = false;
  std::string controller_ = "kuramoto";
  std::map<std::string, std::vector<ParamValue>> params_;
  std::shared_ptr<const std::vector<std::string>> state_names_;
  std::string scene_ = "flat";
  std::map<std::string, ObstacleSpec> obstacles_;
  std::uint64_t next_obstacle_ = 1;
  std::uint64_t scene_revision_ = 1;
  bool recording_ = false;
  std::string record_file_;
  std::uint64_t record_rows_ = 0;
  std::string inline_scene_;
  std::vector<DriveRequest> drives_;
  std::function<void(const DriveRequest&)> drive_hook_;
  std::atomic<bool> throw_on_status_{false};
  std::atomic<std::uint64_t> ticks_{0};
  std::thread thread_;
};

}  // namespace wheg::net::testing
