#include <chrono>
#include <nlohmann/json.hpp>

#include <wheg/hardware/hardware_session.hpp>
#include <wheg/hardware/realtime.hpp>
#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_json.hpp>

namespace wheg::hardware {
namespace {

constexpr const char* kNotHere = "not available with the odrive backend";

}  // namespace

HardwareSession::HardwareSession(HardwareSessionConfig config, ControllerCatalog catalog,
                                 RobotParts parts, CanBus& bus, Clock& clock)
    : config_(std::move(config)),
      catalog_(std::move(catalog)),
      parts_(std::move(parts)),
      clock_(clock),
      backend_(config_.robot, bus, clock, config_.hardware),
      mailbox_(config_.initial_command),
      recording_(config_.data_dir) {
  scene_json_ = hardware_scene_json(parts_, "hardware (" + config_.bus_name + ")", 1);
}

Expected<std::unique_ptr<HardwareSession>> HardwareSession::create(HardwareSessionConfig config,
                                                                   ControllerCatalog catalog,
                                                                   CanBus& bus, Clock& clock) {
  if (!(config.period_s > 0.0)) return Error{"must be > 0", "period_s"};
  if (!catalog.create) return Error{"no controller factory", "controller"};
  auto parts = RobotParts::build(config.robot);
  if (!parts) return parts.error();
  auto controller = catalog.create(config.controller, config.params, config.robot);
  if (!controller) return controller.error();
  std::unique_ptr<HardwareSession> session(new HardwareSession(
      std::move(config), std::move(catalog), std::move(parts).value(), bus, clock));
  session->controller_ = std::move(controller).value();
  session->controller_name_ = session->config_.controller;
  session->controller_params_ = session->config_.params;
  if (auto s = session->backend_.configure(); !s) return s.error();
  return session;
}

HardwareSession::~HardwareSession() {
  stop();
}

// ---- the loop thread ---------------------------------------------------------------------

Status HardwareSession::activate(std::unique_ptr<Controller> controller) {
  backend_.clear_fault();
  auto loop = std::make_unique<ControlLoop>(backend_, *controller, config_.period_s);
  const Status started = loop->start(config_.seed);
  loop_ = std::move(loop);
  controller_ = std::move(controller);
  const auto names = controller_->state_names();
  state_names_ = std::make_shared<const std::vector<std::string>>(names.begin(), names.end());
  fault_reported_ = false;
  idle_state_.reset();
  idle_ticks_ = 0;
  window_start_ = clock_.now();
  window_ticks_ = 0;
  if (!started) {
    note_fault();
  } else {
    std::lock_guard lock(mutex_);
    fault_.reset();
    paused_ = false;
  }
  publish_snapshot();
  return started;
}

void HardwareSession::note_fault() {
  // The backend's own reason names the event and the axis; a controller fault or a failed
  // activation is only known to the loop.
  std::string cause = backend_.fault_reason();
  std::string source = "hardware";
  if (const auto& f = loop_->fault()) {
    if (cause.empty()) cause = f->source + ": " + f->message;
    source = f->source;
  }
  if (cause.empty()) cause = "stopped";
  {
    std::lock_guard lock(mutex_);
    fault_ = cause + "; all axes commanded IDLE";
  }
  if (!fault_reported_) {
    fault_reported_ = true;
    events_.push(loop_->last().state.t_s, EventKind::fault, source,
                 cause + " (all axes IDLE; sim reset clears the fault and re-activates)");
  }
}

void HardwareSession::tick_once() {
  const auto take = mailbox_.take(std::chrono::steady_clock::now());
  deadman_stopped_ = take.deadman_stopped;
  if (take.deadman_tripped) {
    // On the real robot a silent operator is a fault like any other (issue 8's safety
    // list): every axis to IDLE now, and it stays so until a sim reset.
    events_.push(loop_->last().state.t_s, EventKind::deadman, "loop",
                 "no drive command within the deadman time: all axes IDLE");
    if (!loop_->faulted()) emergency_stop("deadman: no drive command within deadman_s");
  }
  if (loop_->faulted()) {
    // Idle: keep draining the bus (so it never fills) at the control period, and keep the
    // telemetry going with what the boards still report (wheels turned by hand).
    RobotState observed = idle_state_.value_or(loop_->last().state);
    if (backend_.observe(observed)) idle_state_ = observed;
    ++idle_ticks_;
    clock_.sleep_until(clock_.now() + seconds_to_ns(config_.period_s));
    return;
  }
  if (auto s = loop_->tick(take.command); !s) note_fault();
  recording_.write(loop_->last(), controller_->state_values());
  ++window_ticks_;
}

void HardwareSession::publish_snapshot() {
  auto snap = std::make_shared<Snapshot>();
  const TickRecord& last = loop_->last();
  // While faulted the loop only observes: its ticks count on, the hubs are what the boards
  // report, the targets and the command are the last ones sent.
  snap->seq = last.seq + idle_ticks_;
  snap->state = idle_state_ && loop_->faulted() ? *idle_state_ : last.state;
  snap->command = last.command;
  snap->deadman_stopped = deadman_stopped_;
  snap->targets = last.targets;
  snap->controller_state_names = state_names_;
  const auto values = controller_->state_values();
  snap->controller_state_values.assign(values.begin(), values.end());
  parts_.poses(snap->state.hubs, last.command.h_m, part_poses_);
  snap->parts = part_poses_;
  snap->scene_revision = 1;
  snap->rate = 1.0;
  std::lock_guard lock(mutex_);
  snap->controller = controller_name_;
  snap->real_time_factor = rtf_;
  snap->paused = paused_;
  snapshot_.publish(std::move(snap));
}

void HardwareSession::run() {
  if (config_.realtime_priority > 0) {
    if (auto s = make_this_thread_realtime(config_.realtime_priority); !s) {
      events_.push(0.0, EventKind::info, "loop", "normal priority: " + s.error().describe());
    }
  }
  window_start_ = clock_.now();
  window_ticks_ = 0;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    const auto tasks = tasks_.take();
    for (auto& task : tasks) task();
    if (tasks.empty() && !loop_->faulted()) {
      tick_timing_.tick(std::chrono::steady_clock::now(), config_.period_s);
    } else {
      tick_timing_.restart();  // a re-activation or an idle (faulted) loop: not jitter
    }
    tick_once();
    publish_snapshot();
    const Nanoseconds now = clock_.now();
    const double window_s = ns_to_seconds(now - window_start_);
    if (window_s >= 0.5) {
      std::lock_guard lock(mutex_);
      rtf_ = static_cast<double>(window_ticks_) * config_.period_s / window_s;
      window_start_ = now;
      window_ticks_ = 0;
    }
  }
}

Status HardwareSession::start() {
  if (thread_.joinable()) return {};
  auto controller = std::move(controller_);
  if (!controller) {
    auto created = catalog_.create(controller_name_, controller_params_, config_.robot);
    if (!created) return created.error();
    controller = std::move(created).value();
  }
  const Status activated = activate(std::move(controller));
  thread_ = std::thread([this] { run(); });
  return activated;
}

void HardwareSession::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tasks_.close();
  if (thread_.joinable()) thread_.join();
  tasks_.drop();
  backend_.stop();
  recording_.close();
}

Status HardwareSession::call(std::function<Status()> task) {
  if (!thread_.joinable()) return task();  // not started: the caller owns the loop
  return tasks_.call(std::move(task));
}

// ---- fast paths --------------------------------------------------------------------------

DriveLimits HardwareSession::drive_limits() const {
  DriveLimits limits;
  const kin::HeightRange range = kin::height_range(config_.robot);
  limits.h_min_m = range.min_m;
  limits.h_max_m = range.max_m;
  return limits;
}

Status HardwareSession::drive(const DriveRequest& request) {
  mailbox_.post(request);  // while faulted it waits for the reset, which stops it first
  return {};
}

std::shared_ptr<const Snapshot> HardwareSession::latest() const {
  return snapshot_.load();
}

EventBatch HardwareSession::events_after(std::uint64_t after_seq, std::size_t max_count) const {
  return events_.after(after_seq, max_count);
}

void HardwareSession::publish_event(EventKind kind, std::string source, std::string message) {
  publish_session_event(mailbox_, snapshot_, events_, kind, std::move(source), std::move(message));
}

bool HardwareSession::faulted_locked() const {
  return fault_.has_value() || backend_.faulted();
}

SessionStatus HardwareSession::status_locked() const {
  SessionStatus s;
  const TickTiming::Summary timing = tick_timing_.summary();
  s.tick_periods = timing.periods;
  s.tick_period_error_p99_s = timing.period_error_p99_s;
  s.tick_period_error_max_s = timing.period_error_max_s;
  if (const auto snap = snapshot_.load()) {
    s.t_s = snap->state.t_s;
    s.seq = snap->seq;
  }
  s.period_s = config_.period_s;
  s.paused = paused_;
  s.rate = 1.0;
  s.real_time_factor = rtf_;
  s.robot = config_.robot.name;
  s.scene = "hardware (" + config_.bus_name + ")";
  s.controller = controller_name_;
  const RecordInfo record = recording_.info();
  s.recording = record.recording;
  s.record_file = record.file;
  s.faulted = faulted_locked();
  if (fault_) {
    s.fault = *fault_;
  } else if (s.faulted) {
    s.fault = backend_.fault_reason() + "; all axes commanded IDLE";
  }
  return s;
}

SessionStatus HardwareSession::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

void HardwareSession::emergency_stop(std::string_view reason) {
  backend_.emergency_stop(reason);
  events_.push(status().t_s, EventKind::info, "session",
               "emergency stop: " + std::string(reason) + ": IDLE sent to all axes");
}

// ---- requests ----------------------------------------------------------------------------

Expected<SessionStatus> HardwareSession::sim(const SimAction& action) {
  switch (action.kind) {
    case SimActionKind::pause: {
      // The page's emergency stop (a zero drive, then pause): on hardware, IDLE at once.
      {
        std::lock_guard lock(mutex_);
        paused_ = true;
      }
      emergency_stop("sim pause (e-stop)");
      return status();
    }
    case SimActionKind::resume: {
      std::lock_guard lock(mutex_);
      if (faulted_locked()) {
        return Error{"the robot is stopped (" + status_locked().fault +
                         "); sim reset clears the fault and re-activates the axes",
                     "action"};
      }
      paused_ = false;
      return status_locked();
    }
    case SimActionKind::step:
      return Error{std::string(kNotHere) + ": the robot runs in real time", "action"};
    case SimActionKind::rate:
      if (action.rate != 1.0) {
        return Error{"must be 1: the odrive backend runs in real time only", "rate"};
      }
      return status();
    case SimActionKind::reset: {
      auto s = call([this, seed = action.seed]() -> Status {
        if (seed) config_.seed = *seed;
        mailbox_.stop_now();
        std::string name;
        ControllerParams params;
        {
          std::lock_guard lock(mutex_);
          name = controller_name_;
          params = controller_params_;
        }
        auto controller = catalog_.create(name, params, config_.robot);
        if (!controller) return controller.error();
        return activate(std::move(controller).value());
      });
      if (!s) return s.error();
      events_.push(0.0, EventKind::sim, "sim",
                   "reset: fault cleared, every axis in CLOSED_LOOP_CONTROL");
      return status();
    }
  }
  return Error{"unknown action", "action"};
}

ControllerList HardwareSession::controllers() const {
  ControllerList list;
  list.available = catalog_.available;
  std::lock_guard lock(mutex_);
  list.current = controller_name_;
  for (const auto& info : catalog_.available) {
    if (info.name != list.current) continue;
    for (const auto& p : info.params) {
      auto it = controller_params_.find(p.name);
      list.values.push_back(
          {p.name, it != controller_params_.end() ? it->second : p.default_value});
    }
  }
  return list;
}

Expected<ControllerList> HardwareSession::change_controller(const ControllerChange& change) {
  std::string current;
  ControllerParams params;
  {
    std::lock_guard lock(mutex_);
    if (faulted_locked()) {
      return Error{"the robot is stopped (" + status_locked().fault + "); sim reset first", "name"};
    }
    current = controller_name_;
    params = controller_params_;
  }
  const std::string name = change.name.value_or(current);
  const ControllerInfo* info = nullptr;
  for (const auto& c : catalog_.available) {
    if (c.name == name) info = &c;
  }
  if (info == nullptr) return Error{"no controller of that name is installed", "name"};
  if (name != current) params.clear();
  for (const auto& p : change.params) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : info->params) {
      if (s.name == p.name) spec = &s;
    }
    if (spec == nullptr) return Error{"unknown parameter of " + name, "params." + p.name};
    if (!(p.value >= spec->min && p.value <= spec->max)) {
      return Error{"must be in [" + std::to_string(spec->min) + ", " + std::to_string(spec->max) +
                       "] " + spec->unit,
                   "params." + p.name};
    }
    params[p.name] = p.value;
  }
  auto created = catalog_.create(name, params, config_.robot);
  if (!created) return created.error();
  auto controller = std::make_shared<std::unique_ptr<Controller>>(std::move(created).value());
  auto s = call([this, controller, name, params]() -> Status {
    if (loop_->faulted()) return Error{"the robot is stopped; sim reset first", "name"};
    // The backend stays active: the new controller starts from the measured hubs.
    auto loop = std::make_unique<ControlLoop>(backend_, **controller, config_.period_s);
    if (auto r = loop->resume(config_.seed); !r) return r;
    loop_ = std::move(loop);
    controller_ = std::move(*controller);
    const auto names = controller_->state_names();
    state_names_ = std::make_shared<const std::vector<std::string>>(names.begin(), names.end());
    {
      std::lock_guard lock(mutex_);
      controller_name_ = name;
      controller_params_ = params;
    }
    publish_snapshot();
    return {};
  });
  if (!s) return s.error();
  events_.push(status().t_s, EventKind::controller, "session", "controller " + name);
  return controllers();
}

std::vector<std::string> HardwareSession::scenes() const {
  return {};
}

Status HardwareSession::load_scene(const SceneSource&) {
  return Error{std::string(kNotHere) + " (the real robot has no scene to load)", "op"};
}

Expected<std::string> HardwareSession::spawn(const wheg::ObstacleSpec&) {
  return Error{std::string(kNotHere) + " (obstacles exist only in the simulation)", "op"};
}

Status HardwareSession::remove(std::string_view) {
  return Error{std::string(kNotHere) + " (obstacles exist only in the simulation)", "op"};
}

std::string HardwareSession::scene_json() const {
  return scene_json_;
}

std::string HardwareSession::robot_json() const {
  return robot_to_json(config_.robot).dump();
}

Expected<RecordInfo> HardwareSession::record(const RecordRequest& request) {
  Expected<RecordInfo> info = Error{"not run", "action"};
  auto s = call([this, &request, &info] {
    const std::vector<std::string> no_names;
    info = recording_.apply(request, loop_ ? loop_->last().seq : 0,
                            state_names_ ? *state_names_ : no_names);
    return info ? Status{} : Status(info.error());
  });
  if (!s) return s.error();
  events_.push(status().t_s, EventKind::record, "session",
               (info->recording ? "recording to " : "recorded ") + info->file);
  return info;
}

}  // namespace wheg::hardware
