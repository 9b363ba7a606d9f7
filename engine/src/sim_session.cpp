#include <chrono>
#include <cmath>
#include <future>
#include <nlohmann/json.hpp>

#include <wheg/engine/scene_document.hpp>
#include <wheg/engine/sim_session.hpp>
#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_json.hpp>

namespace wheg::engine {
namespace {

using Clock = std::chrono::steady_clock;

double yaw_of(const std::array<double, 4>& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

// The engine's obstacle for a run-time spawn request of the protocol.
engine::ObstacleSpec obstacle_from_request(const wheg::ObstacleSpec& request, std::string id) {
  engine::ObstacleSpec o;
  o.label = std::move(id);
  o.position_m = {request.p_world_m[0], request.p_world_m[1]};
  o.base_z_m = request.p_world_m[2];
  o.yaw_rad = request.yaw_rad;
  switch (request.kind) {
    case wheg::ObstacleKind::box:
    case wheg::ObstacleKind::step:
      o.kind = engine::ObstacleKind::box;
      o.size_m = request.size_m;
      break;
    case wheg::ObstacleKind::pipe:
      o.kind = engine::ObstacleKind::pipe;
      o.diameter_m = 2.0 * request.radius_m;
      o.length_m = request.length_m;
      break;
    case wheg::ObstacleKind::rock: {
      o.kind = engine::ObstacleKind::rocks;
      o.count = 1;
      o.seed = request.seed;
      o.area_min_m = o.position_m;
      o.area_max_m = o.position_m;
      const double d = std::max({request.size_m[0], request.size_m[1], request.size_m[2]});
      o.rock_size_m = {0.8 * d, d};
      break;
    }
  }
  return o;
}

}  // namespace

SimSession::SimSession(SimSessionConfig config, ControllerCatalog catalog)
    : config_(std::move(config)),
      catalog_(std::move(catalog)),
      mailbox_(config_.initial_command),
      recording_(config_.data_dir),
      rate_(config_.rate) {}

Expected<std::unique_ptr<SimSession>> SimSession::create(SimSessionConfig config,
                                                         ControllerCatalog catalog) {
  std::unique_ptr<SimSession> session(new SimSession(std::move(config), std::move(catalog)));
  auto controller = session->catalog_.create(session->config_.controller, session->config_.params,
                                             session->config_.robot);
  if (!controller) return controller.error();
  Scene scene = session->config_.scene;
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    if (scene.obstacles[i].label.empty()) scene.obstacles[i].label = "scene" + std::to_string(i);
  }
  auto rig = session->build_rig(std::move(scene), std::move(controller).value(), std::nullopt);
  if (!rig) return rig.error();
  session->controller_name_ = session->config_.controller;
  session->controller_params_ = session->config_.params;
  if (auto s = session->install_rig(std::move(rig).value()); !s) return s.error();
  return session;
}

SimSession::~SimSession() {
  stop();
}

Expected<SimSession::Rig> SimSession::build_rig(Scene scene, std::unique_ptr<Controller> controller,
                                                std::optional<RobotStart> start) const {
  SimOptions options;
  options.world.fidelity =
      config_.fidelity.value_or(scene.fidelity.value_or(Fidelity::articulated));
  options.world.seed = config_.seed;
  options.world.start = std::move(start);
  options.record_poses = false;
  Rig rig;
  rig.scene = scene;
  rig.backend = std::make_unique<SimBackend>(config_.robot, std::move(scene), options);
  rig.controller = std::move(controller);
  rig.loop = std::make_unique<ControlLoop>(*rig.backend, *rig.controller, config_.period_s);
  if (auto s = rig.loop->start(config_.seed); !s) return s.error();
  return rig;
}

Status SimSession::install_rig(Rig rig) {
  rig_ = std::move(rig);
  const auto names = rig_.controller->state_names();
  state_names_ = std::make_shared<const std::vector<std::string>>(names.begin(), names.end());
  {
    std::lock_guard lock(mutex_);
    scene_name_ = rig_.scene.name;
    fault_.reset();
  }
  refresh_scene_json();
  publish_snapshot();
  return {};
}

void SimSession::refresh_scene_json() {
  const World* world = rig_.backend->world();
  std::lock_guard lock(mutex_);
  ++scene_revision_;
  scene_json_ = world != nullptr ? scene_document(*world, scene_revision_, 256) : "{}";
}

void SimSession::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void SimSession::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tasks_.close();
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  tasks_.drop();
  if (rig_.loop) rig_.loop->stop();
  recording_.close();
}

void SimSession::publish_snapshot() {
  auto snap = std::make_shared<Snapshot>();
  const TickRecord& last = rig_.loop->last();
  snap->seq = last.seq;
  snap->state = last.state;
  snap->command = last.command;
  snap->targets = last.targets;
  snap->controller = controller_name_;
  snap->controller_state_names = state_names_;
  const auto values = rig_.controller->state_values();
  snap->controller_state_values.assign(values.begin(), values.end());
  if (const World* world = rig_.backend->world()) {
    std::vector<Pose> poses;
    world->part_poses(poses);
    snap->parts.reserve(poses.size());
    for (const auto& p : poses) snap->parts.push_back(PartPose{p.p_m, p.q});
    const auto& contacts = world->arc_contacts();
    const int n_arcs = config_.robot.wheels[0].n_arcs;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      if (contacts[i].contacts == 0) continue;
      wheg::ArcContact c;
      c.wheel = static_cast<std::uint32_t>(i / static_cast<std::size_t>(n_arcs));
      c.arc = static_cast<std::uint32_t>(i % static_cast<std::size_t>(n_arcs));
      c.force_world_n = contacts[i].f_world_n;
      snap->contacts.push_back(c);
    }
  }
  std::lock_guard lock(mutex_);
  snap->scene_revision = scene_revision_;
  snap->real_time_factor = rtf_;
  snap->rate = rate_;
  snap->paused = paused_;
  snap->deadman_stopped = deadman_stopped_;
  snapshot_.publish(std::move(snap));
}

void SimSession::tick_once() {
  const auto take = mailbox_.take(Clock::now());
  deadman_stopped_ = take.deadman_stopped;
  if (take.deadman_tripped) {
    events_.push(rig_.loop->last().state.t_s, EventKind::deadman, "loop",
                 "no drive command within the deadman time: stopped");
  }
  if (rig_.loop->faulted()) return;
  if (auto s = rig_.loop->tick(take.command); !s) {
    const auto& f = *rig_.loop->fault();
    {
      std::lock_guard lock(mutex_);
      fault_ = f.source + ": " + f.message;
    }
    events_.push(f.t_s, EventKind::fault, f.source,
                 f.message + " (robot stopped; sim reset restarts)");
  }
  recording_.write(rig_.loop->last(), rig_.controller->state_values());
}

void SimSession::run() {
  auto next = Clock::now();
  auto window_start = next;
  double window_sim_s = 0.0;
  for (;;) {
    bool paused = false;
    double rate = 1.0;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      paused = paused_;
      rate = rate_;
    }
    const auto tasks = tasks_.take();
    for (auto& task : tasks) task();

    const bool stepping = steps_left_ > 0;
    if (paused || stepping || !tasks.empty()) {
      // No real-time period across a pause, a single step or a request that rebuilt the
      // world (a scene load): those gaps are asked for, not jitter.
      tick_timing_.restart();
    } else {
      tick_timing_.tick(Clock::now(), rate > 0.0 ? config_.period_s / rate : 0.0);
    }
    if (!paused || stepping) {
      tick_once();
      window_sim_s += config_.period_s;
      if (stepping && --steps_left_ == 0) {
        for (auto& done : after_steps_) done();
        after_steps_.clear();
      }
      publish_snapshot();
    }

    const auto now = Clock::now();
    const double window_s = std::chrono::duration<double>(now - window_start).count();
    if (window_s >= 0.5) {
      std::lock_guard lock(mutex_);
      rtf_ = window_sim_s / window_s;
      window_start = now;
      window_sim_s = 0.0;
    }

    std::unique_lock lock(mutex_);
    if (paused_ && steps_left_ == 0) {
      rtf_ = 0.0;
      wake_.wait_for(lock, std::chrono::milliseconds(50),
                     [this] { return stopping_ || tasks_.pending() || !paused_; });
      next = Clock::now();
    } else if (rate_ > 0.0 && steps_left_ == 0) {
      next += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(config_.period_s / rate_));
      // Fell far behind (a slow step, a debugger): catch up from now, do not spiral.
      if (next < now - std::chrono::milliseconds(200)) next = now;
      wake_.wait_until(lock, next, [this] { return stopping_ || tasks_.pending(); });
    } else {
      next = now;
    }
  }
}

Status SimSession::call(std::function<Status()> task) {
  if (!thread_.joinable()) return task();  // not started: the caller owns the rig
  return tasks_.call(std::move(task));
}

DriveLimits SimSession::drive_limits() const {
  DriveLimits limits;
  const kin::HeightRange range = kin::height_range(config_.robot);
  limits.h_min_m = range.min_m;
  limits.h_max_m = range.max_m;
  limits.v_max_m_s = 1.0;
  limits.w_max_rad_s = 3.0;
  return limits;
}

Status SimSession::drive(const DriveRequest& request) {
  mailbox_.post(request);
  return {};
}

std::shared_ptr<const Snapshot> SimSession::latest() const {
  return snapshot_.load();
}

EventBatch SimSession::events_after(std::uint64_t after_seq, std::size_t max_count) const {
  return events_.after(after_seq, max_count);
}

void SimSession::publish_event(EventKind kind, std::string source, std::string message) {
  publish_session_event(mailbox_, snapshot_, events_, kind, std::move(source), std::move(message));
}

SessionStatus SimSession::status_locked() const {
  SessionStatus s;
  const auto snap = snapshot_.load();
  if (snap) {
    s.t_s = snap->state.t_s;
    s.seq = snap->seq;
  }
  s.period_s = config_.period_s;
  s.paused = paused_;
  s.rate = rate_;
  s.real_time_factor = rtf_;
  const TickTiming::Summary timing = tick_timing_.summary();
  s.tick_periods = timing.periods;
  s.tick_period_error_p99_s = timing.period_error_p99_s;
  s.tick_period_error_max_s = timing.period_error_max_s;
  s.robot = config_.robot.name;
  s.scene = scene_name_;
  s.controller = snap ? snap->controller : controller_name_;
  const RecordInfo record = recording_.info();
  s.recording = record.recording;
  s.record_file = record.file;
  s.faulted = fault_.has_value();
  s.fault = fault_.value_or("");
  return s;
}

SessionStatus SimSession::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

Expected<SessionStatus> SimSession::sim(const SimAction& action) {
  switch (action.kind) {
    case SimActionKind::pause:
    case SimActionKind::resume: {
      {
        std::lock_guard lock(mutex_);
        paused_ = action.kind == SimActionKind::pause;
      }
      wake_.notify_all();
      events_.push(status().t_s, EventKind::sim, "sim",
                   action.kind == SimActionKind::pause ? "paused" : "resumed");
      return status();
    }
    case SimActionKind::rate: {
      if (!(action.rate >= 0.0) || action.rate > 1000.0) {
        return Error{"must be in [0, 1000] (0 = as fast as possible)", "rate"};
      }
      {
        std::lock_guard lock(mutex_);
        rate_ = action.rate;
      }
      wake_.notify_all();
      return status();
    }
    case SimActionKind::step: {
      {
        std::lock_guard lock(mutex_);
        paused_ = true;
      }
      auto done = std::make_shared<std::promise<void>>();
      auto future = done->get_future();
      auto s = call([this, steps = action.steps, done] {
        steps_left_ += steps;
        after_steps_.push_back([done] { done->set_value(); });
        return Status{};
      });
      if (!s) return s.error();
      future.wait();
      return status();
    }
    case SimActionKind::reset: {
      auto s = call([this, seed = action.seed] {
        if (seed) config_.seed = *seed;
        return rebuild_scene(rig_.scene, false);
      });
      if (!s) return s.error();
      events_.push(0.0, EventKind::sim, "sim", "reset");
      return status();
    }
  }
  return Error{"unknown action", "action"};
}

ControllerList SimSession::controllers() const {
  ControllerList list;
  list.available = catalog_.available;
  std::lock_guard lock(mutex_);
  list.current = status_locked().controller;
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

Expected<ControllerList> SimSession::change_controller(const ControllerChange& change) {
  const std::string name = change.name.value_or(status().controller);
  const ControllerInfo* info = nullptr;
  for (const auto& c : catalog_.available) {
    if (c.name == name) info = &c;
  }
  if (info == nullptr) return Error{"no controller of that name is installed", "name"};
  ControllerParams params =
      change.name && *change.name != controller_name_ ? ControllerParams{} : controller_params_;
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
  auto s = call([this, controller, name, params] {
    auto loop = std::make_unique<ControlLoop>(*rig_.backend, **controller, config_.period_s);
    if (auto r = loop->resume(config_.seed); !r) return r;
    rig_.loop = std::move(loop);
    rig_.controller = std::move(*controller);
    {
      std::lock_guard lock(mutex_);
      controller_name_ = name;
      controller_params_ = params;
    }
    const auto names = rig_.controller->state_names();
    state_names_ = std::make_shared<const std::vector<std::string>>(names.begin(), names.end());
    {
      std::lock_guard lock(mutex_);
      fault_.reset();
    }
    publish_snapshot();
    return Status{};
  });
  if (!s) return s.error();
  events_.push(status().t_s, EventKind::controller, "session", "controller " + name);
  return controllers();
}

std::vector<std::string> SimSession::scenes() const {
  return scene_names(config_.asset_dir);
}

Status SimSession::rebuild_scene(Scene scene, bool keep_pose) {
  std::optional<RobotStart> start;
  if (keep_pose) {
    const auto& st = rig_.loop->last().state;
    RobotStart here = scene.start;
    here.position_m = {st.body_pose.p_world_body_m[0], st.body_pose.p_world_body_m[1]};
    here.yaw_rad = yaw_of(st.body_pose.q_world_body);
    const auto& cmd = rig_.loop->last().command;
    if (cmd.mode == WheelMode::legged) here.height_m = cmd.h_m;
    for (std::size_t w = 0; w < kWheelCount; ++w)
      here.outer_hub_rad[w] = st.hubs[outer_hub(w)].pos_rad;
    start = here;
  }
  auto controller = catalog_.create(controller_name_, controller_params_, config_.robot);
  if (!controller) return controller.error();
  auto rig = build_rig(std::move(scene), std::move(controller).value(), start);
  if (!rig) return rig.error();
  return install_rig(std::move(rig).value());
}

Status SimSession::load_scene(const SceneSource& source) {
  Expected<Scene> scene = source.inline_json.empty()
                              ? load_scene_spec(config_.asset_dir, source.name)
                              : parse_scene(source.inline_json, config_.asset_dir / "scenes");
  if (!scene) return Error{scene.error().message, "scene." + scene.error().field};
  Scene s = std::move(scene).value();
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    if (s.obstacles[i].label.empty()) s.obstacles[i].label = "scene" + std::to_string(i);
  }
  auto status =
      call([this, s = std::move(s)]() mutable { return rebuild_scene(std::move(s), false); });
  if (status) events_.push(0.0, EventKind::scene, "session", "scene " + scene_name_);
  return status;
}

Expected<std::string> SimSession::spawn(const wheg::ObstacleSpec& spec) {
  std::string id;
  auto s = call([this, &spec, &id] {
    id = "obs" + std::to_string(next_obstacle_++);
    Scene scene = rig_.scene;
    scene.obstacles.push_back(obstacle_from_request(spec, id));
    // ODE geometry is fixed at build time: the world is rebuilt around the robot's
    // current pose (its velocities restart from rest).
    return rebuild_scene(std::move(scene), true);
  });
  if (!s) return s.error();
  events_.push(status().t_s, EventKind::scene, "session", "spawned " + id);
  return id;
}

Status SimSession::remove(std::string_view obstacle_id) {
  const std::string id(obstacle_id);
  auto s = call([this, id] {
    Scene scene = rig_.scene;
    const auto before = scene.obstacles.size();
    std::erase_if(scene.obstacles, [&](const engine::ObstacleSpec& o) { return o.label == id; });
    if (scene.obstacles.size() == before) {
      return Status(Error{"no obstacle with that id in the scene", "obstacle"});
    }
    return rebuild_scene(std::move(scene), true);
  });
  if (s) events_.push(status().t_s, EventKind::scene, "session", "removed " + id);
  return s;
}

std::string SimSession::scene_json() const {
  std::lock_guard lock(mutex_);
  return scene_json_;
}

std::string SimSession::robot_json() const {
  return robot_to_json(config_.robot).dump();
}

Expected<RecordInfo> SimSession::record(const RecordRequest& request) {
  Expected<RecordInfo> info = Error{"not run", "action"};
  auto s = call([this, &request, &info] {
    info = recording_.apply(request, rig_.loop->last().seq, *state_names_);
    return info ? Status{} : Status(info.error());
  });
  if (!s) return s.error();
  events_.push(status().t_s, EventKind::record, "session",
               (info->recording ? "recording to " : "recorded ") + info->file);
  return info;
}

}  // namespace wheg::engine
