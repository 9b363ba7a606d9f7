#pragma once
// A robot session, simulated or real, as the network layer sees it. Declared here,
// implemented once by the SessionRunner (session_runner.hpp) over the simulation's or the
// robot's SessionBackend (and by test doubles), used by net/; only app/ knows both sides.
//
// Threads. The session owns a control loop running on its own thread. Every method below
// may be called from network threads, concurrently, and must be thread-safe:
//  - "fast" methods (drive_limits, drive, stop_motion, latest, events_after, publish_event,
//    status) never block on the loop: they touch a mailbox, a snapshot slot or a small
//    locked log;
//  - the others may wait for the loop to apply a change (load a scene, switch controller);
//    net/ calls them one at a time from a worker thread, never from an I/O thread.
// The three helpers at the end (DriveMailbox, SnapshotSlot, EventLog) implement the fast
// paths (the runner and the test doubles use them).
//
// Deadman: enforced on the loop side, by DriveMailbox::take(), because the loop runs even
// when a network thread stalls. net/ stamps each drive with its arrival time and the
// client's deadman_s; when a moving command gets older than that, the loop gets a stop
// (v = w = 0, same h and mode) and the session publishes one `deadman` event.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/controller_params.hpp>
#include <wheg/core/drive_command.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>

namespace wheg {

using SteadyTime = std::chrono::steady_clock::time_point;

// ---------------------------------------------------------------------------------------
// Telemetry: one immutable value per control tick.

// Pose of one rigid part of the robot (chassis, hubs, arcs, links) in the world frame.
struct PartPose {
  std::array<double, 3> p_world_m{0.0, 0.0, 0.0};
  std::array<double, 4> q_world{1.0, 0.0, 0.0, 0.0};  // unit quaternion w, x, y, z
  bool operator==(const PartPose&) const = default;
};

// The contact force on one arc tip (summed over its contact points this tick).
struct ArcContact {
  std::uint32_t wheel = 0;                             // 0..3, wheel order of robot_state.hpp
  std::uint32_t arc = 0;                               // 0..n_arcs-1
  std::array<double, 3> force_world_n{0.0, 0.0, 0.0};  // force on the arc, world frame
  std::array<double, 3> point_world_m{0.0, 0.0, 0.0};  // centre of the contact points
  bool operator==(const ArcContact&) const = default;
};

struct Snapshot {
  std::uint64_t seq = 0;         // control tick number, increases by one per tick
  RobotState state{};            // t_s, eight hubs, chassis pose
  DriveCommand command{};        // the command applied this tick (after the deadman)
  bool deadman_stopped = false;  // true while the deadman holds the robot stopped
  HubTargets targets{};
  std::string controller;  // name of the running controller
  // Controller state (phases, amplitudes): names fixed per controller, shared across ticks
  // so a snapshot does not copy them; values change every tick. Same length when set.
  std::shared_ptr<const std::vector<std::string>> controller_state_names;
  std::vector<double> controller_state_values;
  std::vector<ArcContact> contacts;  // arcs touching something this tick
  // Every robot part, in the order of the "parts" list of the scene JSON (Session::scene_json).
  std::vector<PartPose> parts;
  std::uint64_t scene_revision = 0;  // bumps on scene load, spawn and remove: refetch the scene
  double real_time_factor = 0.0;     // simulated seconds per wall second, measured
  double rate = 1.0;                 // requested rate, 0 = as fast as possible
  bool paused = false;
};

// ---------------------------------------------------------------------------------------
// Events: faults, deadman stops, control hand-over, scene and controller changes.

enum class EventKind { info = 0, fault, deadman, control, scene, controller, sim, record };

constexpr std::string_view to_string(EventKind kind) {
  switch (kind) {
    case EventKind::info:
      return "info";
    case EventKind::fault:
      return "fault";
    case EventKind::deadman:
      return "deadman";
    case EventKind::control:
      return "control";
    case EventKind::scene:
      return "scene";
    case EventKind::controller:
      return "controller";
    case EventKind::sim:
      return "sim";
    case EventKind::record:
      return "record";
  }
  return "info";
}

// `code` says what happened, for programs (docs/api.md lists them: "deadman", "fault",
// "control_taken", "control_released", "scene_loaded", "controller_changed", ...);
// `message` says it for people and may change wording at any time.
struct SessionEvent {
  std::uint64_t seq = 0;  // assigned by the EventLog, increases by one per event
  double t_s = 0.0;       // simulation time when it happened
  EventKind kind = EventKind::info;
  std::string code;
  std::string source;  // "loop", "controller.update", "net", ...
  std::string message;
};

struct EventBatch {
  std::vector<SessionEvent> events;  // oldest first
  std::uint64_t missed = 0;          // events that fell out of the log before being read
};

// ---------------------------------------------------------------------------------------
// Requests.

// What net/ accepts for a drive command; values outside are refused with the field named.
struct DriveLimits {
  double v_max_m_s = 1.0;    // |v|
  double w_max_rad_s = 3.0;  // |w|
  double h_min_m = 0.05;     // wheel-centre height range the kinematics reaches
  double h_max_m = 0.13;
};

struct DriveRequest {
  DriveCommand command{};
  double deadman_s = 0.5;  // stop when no newer command arrives within this time
  SteadyTime received{};   // stamped by net/ on arrival
};

enum class SimActionKind { pause = 0, resume, step, reset, rate };

struct SimAction {
  SimActionKind kind = SimActionKind::pause;
  std::uint32_t steps = 1;            // step: control ticks to run, then stay paused
  double rate = 1.0;                  // rate: 1 real time, 0 as fast as possible
  std::optional<std::uint64_t> seed;  // reset: new seed, else the current one
};

struct ParamValue {
  std::string name;
  double value = 0.0;
  bool operator==(const ParamValue&) const = default;
};

struct ControllerList {
  std::string current;             // running controller
  std::vector<ParamValue> values;  // its current parameter values
  std::vector<ControllerInfo> available;
};

// Switch controller (when `name` is set) and then set parameters of the (new) current one.
struct ControllerChange {
  std::optional<std::string> name;
  std::vector<ParamValue> params;
};

// Exactly one of the two is non-empty.
struct SceneSource {
  std::string name;         // a scene of Session::scenes(), or a path the session accepts
  std::string inline_json;  // a whole scene document as JSON text
};

enum class ObstacleKind { box = 0, step, pipe, rock };

constexpr std::string_view to_string(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::box:
      return "box";
    case ObstacleKind::step:
      return "step";
    case ObstacleKind::pipe:
      return "pipe";
    case ObstacleKind::rock:
      return "rock";
  }
  return "box";
}

struct ObstacleSpec {
  ObstacleKind kind = ObstacleKind::box;
  std::array<double, 3> p_world_m{0.0, 0.0, 0.0};  // centre; z of the base for step and rock
  double yaw_rad = 0.0;                            // about world z
  std::array<double, 3> size_m{0.1, 0.1, 0.1};     // box, step, rock: extents along x, y, z
  double radius_m = 0.05;                          // pipe: lying along its local y axis
  double length_m = 1.0;                           // pipe
  std::uint64_t seed = 0;                          // rock: shape
};

struct RecordRequest {
  bool start = true;
  std::string file;  // start: plain file name (no folders), under the session's data folder
};

struct RecordInfo {
  bool recording = false;
  std::string file;        // relative to the data folder
  std::uint64_t rows = 0;  // written so far (or in total, after stop)
};

struct SessionStatus {
  double t_s = 0.0;
  std::uint64_t seq = 0;
  double period_s = 0.02;  // control period
  bool paused = false;
  double rate = 1.0;
  double real_time_factor = 0.0;
  // How evenly the loop ticks in real time: |period - period_s / rate| over the last 60 s
  // (tick_timing.hpp); zero periods while paused or running as fast as possible.
  std::size_t tick_periods = 0;
  double tick_period_error_p99_s = 0.0;
  double tick_period_error_max_s = 0.0;
  std::string robot;
  std::string scene;
  std::string controller;
  bool recording = false;
  std::string record_file;
  bool faulted = false;
  std::string fault;  // what stopped the robot, when faulted
};

// ---------------------------------------------------------------------------------------

class SimulationControl;

// What every robot offers, simulated or real.
class Session {
 public:
  virtual ~Session() = default;

  // --- fast: never block on the loop -----------------------------------------------------
  virtual DriveLimits drive_limits() const = 0;
  // Latest value wins; the loop applies it at its next tick (see the deadman above).
  virtual Status drive(const DriveRequest& request) = 0;
  // Stop now (v = w = 0; h and mode kept), as when control changes hands: the next
  // operator starts from rest.
  virtual void stop_motion() = 0;
  // The snapshot of the last completed tick; never null once the session has started.
  virtual std::shared_ptr<const Snapshot> latest() const = 0;
  // Events with seq > after_seq, at most max_count of them.
  virtual EventBatch events_after(std::uint64_t after_seq, std::size_t max_count) const = 0;
  // Add an event from outside the loop (net/ reports control hand-over this way).
  virtual void publish_event(EventKind kind, std::string code, std::string source,
                             std::string message) = 0;
  virtual SessionStatus status() const = 0;

  // --- may block until the loop applies them ---------------------------------------------
  // pause, resume and reset on every robot (on the real one pause is the emergency stop);
  // step and a rate other than 1 only where time is simulated.
  virtual Expected<SessionStatus> sim(const SimAction& action) = 0;

  virtual ControllerList controllers() const = 0;
  // Validates names and ranges against the schema (validate_params). Parameters alone
  // change on the running controller when it can (its state kept), else on a new one.
  virtual Expected<ControllerList> change_controller(const ControllerChange& change) = 0;

  // JSON documents produced by the implementation (core has no JSON library):
  // scene_json: {"name", "terrain": {...}, "obstacles": [{"id", "kind", ...}],
  //              "parts": [{"name", "shape", ...}], ...} with meshes inline or by URL;
  //              parts in the order of Snapshot::parts.
  // robot_json: the robot description in use.
  virtual std::string scene_json() const = 0;
  virtual std::string robot_json() const = 0;

  virtual Expected<RecordInfo> record(const RecordRequest& request) = 0;

  // The simulation's extension (scenes, obstacles), or null on the real robot.
  virtual SimulationControl* simulation() { return nullptr; }
};

// What only a simulated world offers. Thread rules as for Session's blocking methods.
class SimulationControl {
 public:
  virtual ~SimulationControl() = default;
  virtual std::vector<std::string> scenes() const = 0;
  virtual Status load_scene(const SceneSource& source) = 0;
  // Returns the new obstacle's id (as listed in the scene JSON).
  virtual Expected<std::string> spawn(const ObstacleSpec& spec) = 0;
  virtual Status remove(std::string_view obstacle_id) = 0;
};

// ---------------------------------------------------------------------------------------
// Helpers for implementations.

// Latest-value-wins command slot between network threads and the loop.
class DriveMailbox {
 public:
  explicit DriveMailbox(DriveCommand initial = {});

  // Any thread. Replaces the pending command.
  void post(const DriveRequest& request);
  // Any thread: stop now (v = w = 0, h and mode kept), e.g. when the operator leaves.
  void stop_now();

  struct Take {
    DriveCommand command{};
    bool deadman_stopped = false;  // the deadman holds the robot stopped
    bool deadman_tripped = false;  // ... and started doing so with this call
  };
  // Loop thread, once per tick: the command to apply at `now`.
  Take take(SteadyTime now);

 private:
  mutable std::mutex mutex_;
  DriveRequest pending_{};
  bool stopped_ = false;
};

// Holder of the latest snapshot: the loop publishes, readers share it without copying.
class SnapshotSlot {
 public:
  void publish(std::shared_ptr<const Snapshot> snapshot);
  std::shared_ptr<const Snapshot> load() const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const Snapshot> snapshot_;
};

// Bounded log of recent events; readers keep their own cursor (the last seq they saw).
class EventLog {
 public:
  explicit EventLog(std::size_t capacity = 256);

  // Assigns and returns the event's seq.
  std::uint64_t push(double t_s, EventKind kind, std::string code, std::string source,
                     std::string message);
  EventBatch after(std::uint64_t after_seq, std::size_t max_count) const;
  std::uint64_t last_seq() const;

 private:
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::deque<SessionEvent> events_;
  std::uint64_t next_seq_ = 1;
};

}  // namespace wheg
