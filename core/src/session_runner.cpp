#include <chrono>
#include <future>

#include <wheg/core/session_runner.hpp>

namespace wheg {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::string_view kRealTimeOnly = "the robot runs in real time";

}  // namespace

SessionRunner::SessionRunner(SessionRunnerConfig config, ControllerCatalog catalog,
                             std::unique_ptr<SessionBackend> backend,
                             std::unique_ptr<Controller> controller)
    : config_(std::move(config)),
      catalog_(std::move(catalog)),
      backend_(std::move(backend)),
      policy_(backend_->policy()),
      mailbox_(settings_.initial_command),
      recording_(settings_.data_dir),
      seed_(settings_.seed),
      rate_(policy_.real_time_only ? 1.0 : settings_.rate),
      controller_name_(settings_.controller),
      controller_params_(settings_.params) {
  install_controller(std::move(controller), settings_.controller, settings_.params);
  loop_ = std::make_unique<ControlLoop>(backend_->backend(), *controller_, settings_.period_s);
  backend_->attach(*this);
}

Expected<std::unique_ptr<SessionRunner>> SessionRunner::create(
    SessionRunnerConfig config, ControllerCatalog catalog,
    std::unique_ptr<SessionBackend> backend) {
  if (!(config.settings.period_s > 0.0 && config.settings.period_s <= 1.0)) {
    return Error{"must be in (0, 1] s", "period_s", "out_of_range"};
  }
  if (!(config.settings.rate >= 0.0 && config.settings.rate <= 1000.0)) {
    return Error{"must be in [0, 1000] (0 = as fast as possible)", "rate", "out_of_range"};
  }
  if (!catalog.create) return Error{"no controller factory", "controller"};
  if (!backend) return Error{"no backend", "backend"};
  const ControllerInfo* info = nullptr;
  for (const auto& c : catalog.available) {
    if (c.name == config.settings.controller) info = &c;
  }
  if (info == nullptr) {
    return Error{"no controller of that name is installed", "controller", "unknown_name"};
  }
  if (auto s = validate_params(*info, config.settings.params); !s) return s.error();
  auto controller = catalog.create(config.settings.controller, config.settings.params);
  if (!controller) return controller.error();
  return std::unique_ptr<SessionRunner>(new SessionRunner(
      std::move(config), std::move(catalog), std::move(backend), std::move(controller).value()));
}

SessionRunner::~SessionRunner() {
  stop();
}

// ---- the loop thread ---------------------------------------------------------------------

void SessionRunner::install_controller(std::unique_ptr<Controller> controller, std::string name,
                                       ControllerParams params) {
  controller_ = std::move(controller);
  const auto names = controller_->state_names();
  state_names_ = std::make_shared<const std::vector<std::string>>(names.begin(), names.end());
  std::lock_guard lock(mutex_);
  controller_name_ = std::move(name);
  controller_params_ = std::move(params);
}

Status SessionRunner::start() {
  if (thread_.joinable()) return {};
  const Status started = loop_->start(seed_);
  if (!started) note_fault();
  publish_snapshot();
  thread_ = std::thread([this] { run(); });
  return started;
}

void SessionRunner::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tasks_.close();
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  tasks_.drop();
  if (loop_) loop_->stop();
  recording_.close();
}

Status SessionRunner::restart_loop() {
  fault_reported_ = false;
  idle_state_.reset();
  const Status started = loop_->start_on(backend_->backend(), seed_);
  if (!started) {
    note_fault();
  } else {
    std::lock_guard lock(mutex_);
    fault_.reset();
  }
  publish_snapshot();
  return started;
}

Status SessionRunner::reset_loop_thread(std::optional<std::uint64_t> seed) {
  if (seed) seed_ = *seed;
  mailbox_.stop_now();
  if (auto s = backend_->reset(seed_); !s) return s;
  return restart_loop();
}

void SessionRunner::note_fault() {
  // The backend's own reason names the event and the part (an axis); a controller fault is
  // known only to the loop.
  std::string cause = backend_->fault_reason();
  std::string source = "backend";
  if (const auto& f = loop_->fault()) {
    if (cause.empty()) cause = f->source + ": " + f->message;
    source = f->source;
  }
  if (cause.empty()) cause = "stopped";
  {
    std::lock_guard lock(mutex_);
    fault_ = cause;
  }
  if (!fault_reported_) {
    fault_reported_ = true;
    events_.push(loop_->last().state.t_s, EventKind::fault, "fault", source,
                 cause + " (" + policy_.stopped_note + ")");
  }
}

void SessionRunner::tick_once() {
  const auto take = mailbox_.take(Clock::now());
  deadman_stopped_ = take.deadman_stopped;
  if (take.deadman_tripped) {
    events_.push(loop_->last().state.t_s, EventKind::deadman, "deadman", "loop",
                 policy_.deadman_is_fault
                     ? "no drive command within the deadman time: every motor idle"
                     : "no drive command within the deadman time: stopped");
    if (policy_.deadman_is_fault && !loop_->faulted()) {
      backend_->emergency_stop("deadman: no drive command within deadman_s");
    }
  }
  if (loop_->faulted()) {
    RobotState observed = idle_state_.value_or(loop_->last().state);
    if (backend_->idle(settings_.period_s, observed)) {
      idle_state_ = observed;
      ++idle_ticks_;
    }
    return;
  }
  if (auto s = loop_->tick(take.command); !s) note_fault();
  recording_.write(loop_->last(), controller_->state_values());
}

void SessionRunner::publish_snapshot() {
  auto snap = std::make_shared<Snapshot>();
  const TickRecord& last = loop_->last();
  const bool faulted = loop_->faulted();
  // While faulted the loop only observes: its periods count on, the hubs are what the robot
  // still reports, the targets and the command are the last ones sent.
  snap->seq = last.seq + idle_ticks_;
  snap->state = faulted && idle_state_ ? *idle_state_ : last.state;
  snap->command = last.command;
  snap->targets = last.targets;
  snap->deadman_stopped = deadman_stopped_;
  snap->controller_state_names = state_names_;
  const auto values = controller_->state_values();
  snap->controller_state_values.assign(values.begin(), values.end());
  backend_->describe(last, snap->state, *snap);
  snap->scene_revision = backend_->scene_revision();
  {
    std::lock_guard lock(mutex_);
    snap->controller = controller_name_;
    snap->real_time_factor = rtf_;
    snap->rate = rate_;
    snap->paused = paused_;
  }
  snapshot_.publish(std::move(snap));
}

void SessionRunner::run() {
  backend_->on_loop_thread();
  auto next = Clock::now();
  auto window_start = next;
  std::uint64_t window_ticks = 0;
  for (;;) {
    bool paused = false;
    double rate = 1.0;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      // On the real robot a pause is an emergency stop, not frozen time: the loop goes on
      // observing.
      paused = paused_ && !policy_.pause_is_emergency_stop;
      rate = rate_;
    }
    const auto tasks = tasks_.take();
    for (auto& task : tasks) task();

    const bool stepping = steps_left_ > 0;
    if (paused || stepping || !tasks.empty() || loop_->faulted()) {
      // A pause, a single step, a request that rebuilt the world or an idle (faulted) loop:
      // those gaps are asked for, not jitter.
      tick_timing_.restart();
    } else {
      tick_timing_.tick(Clock::now(), rate > 0.0 ? settings_.period_s / rate : 0.0);
    }
    bool waited = false;
    if (!paused || stepping) {
      const std::uint64_t idle_before = idle_ticks_;
      tick_once();
      waited = idle_ticks_ != idle_before;
      if (!loop_->faulted() || waited) ++window_ticks;
      publish_snapshot();
      // After the snapshot: a `step` reply reports the state of its last tick.
      if (stepping && --steps_left_ == 0) {
        for (auto& done : after_steps_) done();
        after_steps_.clear();
      }
    }

    const auto now = Clock::now();
    const double window_s = std::chrono::duration<double>(now - window_start).count();
    if (window_s >= 0.5) {
      std::lock_guard lock(mutex_);
      rtf_ = static_cast<double>(window_ticks) * settings_.period_s / window_s;
      window_start = now;
      window_ticks = 0;
    }

    std::unique_lock lock(mutex_);
    if (paused_ && !policy_.pause_is_emergency_stop && steps_left_ == 0) {
      rtf_ = 0.0;
      wake_.wait_for(lock, std::chrono::milliseconds(50),
                     [this] { return stopping_ || tasks_.pending() || !paused_; });
      next = Clock::now();
    } else if (policy_.real_time_only && (!loop_->faulted() || waited)) {
      next = now;  // the backend's advance() (or idle()) waited for the period
    } else if (rate_ > 0.0 && steps_left_ == 0) {
      next += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(settings_.period_s / rate_));
      // Fell far behind (a slow step, a debugger): catch up from now, do not spiral.
      if (next < now - std::chrono::milliseconds(200)) next = now;
      wake_.wait_until(lock, next, [this] { return stopping_ || tasks_.pending(); });
    } else {
      next = now;
    }
  }
}

Status SessionRunner::run_on_loop(std::function<Status()> task) {
  if (!thread_.joinable()) return task();  // not started: the caller owns the loop
  return tasks_.call(std::move(task));
}

const TickRecord& SessionRunner::last_tick() const {
  return loop_->last();
}

void SessionRunner::publish(EventKind kind, std::string code, std::string source,
                            std::string message) {
  publish_event(kind, std::move(code), std::move(source), std::move(message));
}

// ---- fast paths --------------------------------------------------------------------------

DriveLimits SessionRunner::drive_limits() const {
  return config_.limits;
}

Status SessionRunner::drive(const DriveRequest& request) {
  mailbox_.post(request);  // while faulted it waits for the reset, which stops it first
  return {};
}

void SessionRunner::stop_motion() {
  mailbox_.stop_now();
}

std::shared_ptr<const Snapshot> SessionRunner::latest() const {
  return snapshot_.load();
}

EventBatch SessionRunner::events_after(std::uint64_t after_seq, std::size_t max_count) const {
  return events_.after(after_seq, max_count);
}

void SessionRunner::publish_event(EventKind kind, std::string code, std::string source,
                                  std::string message) {
  const auto snap = snapshot_.load();
  events_.push(snap ? snap->state.t_s : 0.0, kind, std::move(code), std::move(source),
               std::move(message));
}

bool SessionRunner::faulted_locked() const {
  return fault_.has_value() || !backend_->fault_reason().empty();
}

SessionStatus SessionRunner::status_locked() const {
  SessionStatus s;
  if (const auto snap = snapshot_.load()) {
    s.t_s = snap->state.t_s;
    s.seq = snap->seq;
  }
  s.period_s = settings_.period_s;
  s.paused = paused_;
  s.rate = rate_;
  s.real_time_factor = rtf_;
  const TickTiming::Summary timing = tick_timing_.summary();
  s.tick_periods = timing.periods;
  s.tick_period_error_p99_s = timing.period_error_p99_s;
  s.tick_period_error_max_s = timing.period_error_max_s;
  s.robot = config_.robot_name;
  s.scene = backend_->scene_name();
  s.controller = controller_name_;
  const RecordInfo record = recording_.info();
  s.recording = record.recording;
  s.record_file = record.file;
  if (fault_) {
    s.faulted = true;
    s.fault = *fault_ + "; " + policy_.stopped_note;
  } else if (std::string reason = backend_->fault_reason(); !reason.empty()) {
    s.faulted = true;
    s.fault = reason + "; " + policy_.stopped_note;
  }
  return s;
}

SessionStatus SessionRunner::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

// ---- requests ----------------------------------------------------------------------------

Expected<SessionStatus> SessionRunner::sim(const SimAction& action) {
  switch (action.kind) {
    case SimActionKind::pause: {
      {
        std::lock_guard lock(mutex_);
        paused_ = true;
      }
      wake_.notify_all();
      if (policy_.pause_is_emergency_stop) {
        // The page's emergency stop (a zero drive, then pause): every motor idle at once.
        backend_->emergency_stop("sim pause (e-stop)");
        publish_event(EventKind::info, "emergency_stop", "session",
                      "emergency stop: sim pause: every motor idle");
      } else {
        publish_event(EventKind::sim, "paused", "sim", "paused");
      }
      return status();
    }
    case SimActionKind::resume: {
      {
        std::lock_guard lock(mutex_);
        if (policy_.faults_latch && faulted_locked()) {
          return Error{"the robot is stopped (" + status_locked().fault +
                           "); sim reset clears the fault and re-activates the motors",
                       "action", "faulted"};
        }
        paused_ = false;
      }
      wake_.notify_all();
      if (!policy_.pause_is_emergency_stop) {
        publish_event(EventKind::sim, "resumed", "sim", "resumed");
      }
      return status();
    }
    case SimActionKind::rate: {
      if (policy_.real_time_only && action.rate != 1.0) {
        return Error{"must be 1: " + std::string(kRealTimeOnly), "rate", "out_of_range"};
      }
      if (!(action.rate >= 0.0) || action.rate > 1000.0) {
        return Error{"must be in [0, 1000] (0 = as fast as possible)", "rate", "out_of_range"};
      }
      {
        std::lock_guard lock(mutex_);
        rate_ = action.rate;
      }
      wake_.notify_all();
      return status();
    }
    case SimActionKind::step: {
      if (policy_.real_time_only) {
        return Error{"not available here: " + std::string(kRealTimeOnly), "action", "unsupported"};
      }
      {
        std::lock_guard lock(mutex_);
        paused_ = true;
      }
      auto done = std::make_shared<std::promise<void>>();
      auto future = done->get_future();
      auto s = run_on_loop([this, steps = action.steps, done] {
        steps_left_ += steps;
        after_steps_.push_back([done] { done->set_value(); });
        return Status{};
      });
      if (!s) return s.error();
      future.wait();
      return status();
    }
    case SimActionKind::reset: {
      {
        std::lock_guard lock(mutex_);
        if (policy_.pause_is_emergency_stop) paused_ = false;
      }
      auto s = run_on_loop([this, seed = action.seed] { return reset_loop_thread(seed); });
      if (!s) return s.error();
      publish_event(EventKind::sim, "reset", "sim",
                    policy_.pause_is_emergency_stop
                        ? "reset: fault cleared, every motor in closed-loop control"
                        : "reset");
      return status();
    }
  }
  return Error{"unknown action", "action"};
}

ControllerList SessionRunner::controllers() const {
  ControllerList list;
  list.available = catalog_.available;
  std::lock_guard lock(mutex_);
  list.current = controller_name_;
  for (const auto& info : catalog_.available) {
    if (info.name != list.current) continue;
    const auto values = param_vector(info, controller_params_);
    for (std::size_t i = 0; i < info.params.size(); ++i) {
      list.values.push_back({info.params[i].name, values[i]});
    }
  }
  return list;
}

Expected<ControllerList> SessionRunner::change_controller(const ControllerChange& change) {
  std::string current;
  ControllerParams params;
  {
    std::lock_guard lock(mutex_);
    if (policy_.faults_latch && faulted_locked()) {
      return Error{"the robot is stopped (" + status_locked().fault + "); sim reset first", "name",
                   "faulted"};
    }
    current = controller_name_;
    params = controller_params_;
  }
  const std::string name = change.name.value_or(current);
  const ControllerInfo* info = nullptr;
  for (const auto& c : catalog_.available) {
    if (c.name == name) info = &c;
  }
  if (info == nullptr)
    return Error{"no controller of that name is installed", "name", "unknown_name"};
  const bool same = name == current;
  if (!same) params.clear();
  for (const auto& p : change.params) params[p.name] = p.value;
  if (auto s = validate_params(*info, params); !s) return s.error();

  if (same) {
    // Parameters alone: on the running controller when it can, its state kept.
    bool changed_live = false;
    auto s = run_on_loop([this, &params, &changed_live]() -> Status {
      if (auto r = controller_->set_params(params); !r) {
        if (r.error().code == "unsupported") return {};
        return r;
      }
      changed_live = true;
      std::lock_guard lock(mutex_);
      controller_params_ = params;
      return {};
    });
    if (!s) return s.error();
    if (changed_live) {
      publish_event(EventKind::controller, "params_changed", "session",
                    "parameters of " + name + " changed");
      return controllers();
    }
  }

  auto created = catalog_.create(name, params);
  if (!created) return created.error();
  auto controller = std::make_shared<std::unique_ptr<Controller>>(std::move(created).value());
  auto s = run_on_loop([this, controller, name, params]() -> Status {
    if (policy_.faults_latch && loop_->faulted()) {
      return Error{"the robot is stopped; sim reset first", "name", "faulted"};
    }
    // The backend stays active: the new controller starts from the measured hubs, the tick
    // number and the command carry on. The old one lives until the loop has let go of it.
    std::unique_ptr<Controller> old = std::move(controller_);
    install_controller(std::move(*controller), name, params);
    const bool was_faulted = loop_->faulted();
    const Status r = loop_->switch_controller(*controller_, seed_);
    if (r) {
      fault_reported_ = false;
      std::lock_guard lock(mutex_);
      fault_.reset();
    } else if (!was_faulted) {
      note_fault();
    }
    publish_snapshot();
    return r;
  });
  if (!s) return s.error();
  publish_event(EventKind::controller, "controller_changed", "session", "controller " + name);
  return controllers();
}

std::string SessionRunner::scene_json() const {
  return backend_->scene_json();
}

std::string SessionRunner::robot_json() const {
  return config_.robot_json;
}

Expected<RecordInfo> SessionRunner::record(const RecordRequest& request) {
  Expected<RecordInfo> info = Error{"not run", "action"};
  auto s = run_on_loop([this, &request, &info] {
    info = recording_.apply(request, loop_->last().seq, *state_names_);
    return info ? Status{} : Status(info.error());
  });
  if (!s) return s.error();
  publish_event(EventKind::record, info->recording ? "record_started" : "record_stopped", "session",
                (info->recording ? "recording to " : "recorded ") + info->file);
  return info;
}

SimulationControl* SessionRunner::simulation() {
  return backend_->simulation();
}

}  // namespace wheg
