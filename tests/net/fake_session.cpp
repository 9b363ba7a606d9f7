#include "fake_session.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

namespace wheg::net::testing {
namespace {

std::vector<ControllerInfo> available_controllers() {
  return {
      {"kuramoto",
       "Kuramoto phase oscillators",
       {{"k_phase", "1/s", "coupling gain", 2.0, 0.0, 10.0},
        {"a_r", "1/s", "amplitude gain", 20.0, 1.0, 100.0}}},
      {"hopf", "modified Hopf oscillators", {{"mu", "1", "limit cycle radius", 1.0, 0.1, 5.0}}},
      {"direct", "direct drive", {}},
  };
}

std::vector<ParamValue> defaults_of(const ControllerInfo& info) {
  std::vector<ParamValue> values;
  for (const auto& p : info.params) values.push_back({p.name, p.default_value});
  return values;
}

}  // namespace

FakeSession::FakeSession(FakeSessionOptions options) : options_(options) {
  for (const auto& info : available_controllers()) params_[info.name] = defaults_of(info);
  state_names_ = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"phi_0", "phi_1", "phi_2", "phi_3", "r", "x"});
  {
    const std::lock_guard lock(mutex_);
    publish_locked();
  }
  if (options_.run_loop) thread_ = std::thread([this] { loop(); });
}

FakeSession::~FakeSession() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FakeSession::loop() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.period_s));
  auto next = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_);
  while (!stop_) {
    const bool run = !paused_ || steps_pending_ > 0;
    if (run) {
      tick_locked(std::chrono::steady_clock::now());
      if (steps_pending_ > 0 && --steps_pending_ == 0) paused_ = true;
    }
    if (rate_ > 0.0) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period / rate_);
    } else {
      next = std::chrono::steady_clock::now();
    }
    const auto now = std::chrono::steady_clock::now();
    if (next < now - period) next = now;  // fell far behind: do not try to catch up
    wake_.wait_until(lock, next, [&] { return stop_; });
  }
}

void FakeSession::tick_once() {
  const std::lock_guard lock(mutex_);
  tick_locked(std::chrono::steady_clock::now());
}

void FakeSession::tick_locked(SteadyTime now) {
  const auto take = mailbox_.take(now);
  if (take.deadman_tripped) {
    events_.push(t_s_, EventKind::deadman, "deadman", "loop", "no drive command in time: stopped");
  }
  applied_ = take.command;
  deadman_ = take.deadman_stopped;
  const double dt = options_.period_s;
  ++seq_;
  t_s_ += dt;
  x_m_ += applied_.v_m_s * std::cos(yaw_rad_) * dt;
  y_m_ += applied_.v_m_s * std::sin(yaw_rad_) * dt;
  yaw_rad_ += applied_.w_rad_s * dt;
  for (std::size_t i = 0; i < kHubCount; ++i) hub_pos_[i] += applied_.v_m_s / applied_.h_m * dt;
  if (recording_) ++record_rows_;
  ++ticks_;
  publish_locked();
}

void FakeSession::publish_locked() {
  auto s = std::make_shared<Snapshot>();
  s->seq = seq_;
  s->state.t_s = t_s_;
  for (std::size_t i = 0; i < kHubCount; ++i) {
    s->state.hubs[i].pos_rad = hub_pos_[i];
    s->state.hubs[i].vel_rad_s = applied_.v_m_s / applied_.h_m;
  }
  s->state.has_body_pose = true;
  s->state.body_pose.p_world_body_m = {x_m_, y_m_, applied_.h_m};
  s->state.body_pose.q_world_body = {std::cos(yaw_rad_ / 2), 0.0, 0.0, std::sin(yaw_rad_ / 2)};
  s->command = applied_;
  s->deadman_stopped = deadman_;
  for (std::size_t i = 0; i < kHubCount; ++i) {
    s->targets.pos_rad[i] = hub_pos_[i] + 0.01;
    s->targets.vel_rad_s[i] = s->state.hubs[i].vel_rad_s;
  }
  s->controller = controller_;
  s->controller_state_names = state_names_;
  s->controller_state_values.assign(state_names_->size(), 0.0);
  for (std::size_t i = 0; i < s->controller_state_values.size(); ++i) {
    s->controller_state_values[i] = std::fmod(t_s_ * static_cast<double>(i + 1), 6.283185307);
  }
  for (std::size_t i = 0; i < options_.contacts; ++i) {
    s->contacts.push_back(ArcContact{static_cast<std::uint32_t>(i % 4),
                                     static_cast<std::uint32_t>(i % 5),
                                     {0.1, 0.0, 9.81},
                                     {x_m_, y_m_, 0.0}});
  }
  s->parts.resize(options_.parts);
  for (std::size_t i = 0; i < options_.parts; ++i) {
    s->parts[i].p_world_m = {x_m_ + 0.01 * static_cast<double>(i), y_m_, 0.1};
    s->parts[i].q_world = s->state.body_pose.q_world_body;
  }
  s->scene_revision = scene_revision_;
  s->real_time_factor = paused_ ? 0.0 : rate_;
  s->rate = rate_;
  s->paused = paused_;
  slot_.publish(std::move(s));
}

DriveLimits FakeSession::drive_limits() const {
  return DriveLimits{1.0, 3.0, 0.05, 0.13};
}

Status FakeSession::drive(const DriveRequest& request) {
  std::function<void(const DriveRequest&)> hook;
  {
    const std::lock_guard lock(mutex_);
    drives_.push_back(request);
    hook = drive_hook_;
  }
  if (hook) hook(request);
  mailbox_.post(request);
  return {};
}

std::shared_ptr<const Snapshot> FakeSession::latest() const {
  return slot_.load();
}

EventBatch FakeSession::events_after(std::uint64_t after_seq, std::size_t max_count) const {
  return events_.after(after_seq, max_count);
}

void FakeSession::stop_motion() {
  mailbox_.stop_now();
}

void FakeSession::publish_event(EventKind kind, std::string code, std::string source,
                                std::string message) {
  double t = 0.0;
  {
    const std::lock_guard lock(mutex_);
    t = t_s_;
  }
  events_.push(t, kind, std::move(code), std::move(source), std::move(message));
}

SessionStatus FakeSession::status() const {
  if (throw_on_status_) throw std::runtime_error("status exploded");
  const std::lock_guard lock(mutex_);
  SessionStatus s;
  s.t_s = t_s_;
  s.seq = seq_;
  s.period_s = options_.period_s;
  s.paused = paused_;
  s.rate = rate_;
  s.real_time_factor = paused_ ? 0.0 : rate_;
  s.robot = "fake";
  s.scene = scene_;
  s.controller = controller_;
  s.recording = recording_;
  s.record_file = record_file_;
  return s;
}

Expected<SessionStatus> FakeSession::sim(const SimAction& action) {
  {
    const std::lock_guard lock(mutex_);
    switch (action.kind) {
      case SimActionKind::pause:
        paused_ = true;
        break;
      case SimActionKind::resume:
        paused_ = false;
        steps_pending_ = 0;
        break;
      case SimActionKind::step:
        paused_ = true;
        steps_pending_ = action.steps;
        break;
      case SimActionKind::reset:
        t_s_ = 0.0;
        x_m_ = y_m_ = yaw_rad_ = 0.0;
        hub_pos_.fill(0.0);
        if (action.seed) seed_ = *action.seed;
        break;
      case SimActionKind::rate:
        rate_ = action.rate;
        break;
    }
    if (!options_.run_loop && action.kind == SimActionKind::step) {
      for (std::uint32_t i = 0; i < action.steps; ++i)
        tick_locked(std::chrono::steady_clock::now());
      steps_pending_ = 0;
    }
    publish_locked();
  }
  wake_.notify_all();
  return status();
}

ControllerList FakeSession::controllers() const {
  const std::lock_guard lock(mutex_);
  ControllerList list;
  list.current = controller_;
  list.values = params_.at(controller_);
  list.available = available_controllers();
  return list;
}

Expected<ControllerList> FakeSession::change_controller(const ControllerChange& change) {
  {
    const std::lock_guard lock(mutex_);
    const std::string target = change.name.value_or(controller_);
    const auto it = params_.find(target);
    if (it == params_.end()) return Error{"no controller " + target, "name"};
    for (const auto& p : change.params) {
      auto& values = it->second;
      auto v = std::find_if(values.begin(), values.end(),
                            [&](const ParamValue& x) { return x.name == p.name; });
      if (v == values.end()) return Error{"no parameter", "params." + p.name};
      v->value = p.value;
    }
    if (target != controller_) {
      controller_ = target;
      events_.push(t_s_, EventKind::controller, "controller_changed", "session",
                   "switched to " + target);
    }
  }
  return controllers();
}

std::vector<std::string> FakeSession::scenes() const {
  return {"flat", "uniform-1", "step-15cm"};
}

Status FakeSession::load_scene(const SceneSource& source) {
  if (options_.slow_op_delay.count() > 0) std::this_thread::sleep_for(options_.slow_op_delay);
  const std::lock_guard lock(mutex_);
  if (!source.inline_json.empty()) {
    inline_scene_ = source.inline_json;
    scene_ = "inline";
  } else {
    const auto names = scenes();
    if (std::find(names.begin(), names.end(), source.name) == names.end()) {
      return Error{"no scene '" + source.name + "'", "name"};
    }
    scene_ = source.name;
  }
  obstacles_.clear();
  ++scene_revision_;
  events_.push(t_s_, EventKind::scene, "scene_loaded", "session", "loaded " + scene_);
  return {};
}

Expected<std::string> FakeSession::spawn(const ObstacleSpec& spec) {
  const std::lock_guard lock(mutex_);
  if (obstacles_.size() >= 100) return Error{"too many obstacles", "kind"};
  const std::string id = "obs" + std::to_string(next_obstacle_++);
  obstacles_[id] = spec;
  ++scene_revision_;
  return id;
}

Status FakeSession::remove(std::string_view obstacle_id) {
  const std::lock_guard lock(mutex_);
  if (obstacles_.erase(std::string(obstacle_id)) == 0) {
    return Error{"no obstacle '" + std::string(obstacle_id) + "'", "id"};
  }
  ++scene_revision_;
  return {};
}

std::string FakeSession::scene_json() const {
  if (options_.scene_json_delay.count() > 0) std::this_thread::sleep_for(options_.scene_json_delay);
  const std::lock_guard lock(mutex_);
  nlohmann::json scene;
  scene["name"] = scene_;
  scene["terrain"] = {{"kind", "flat"}};
  scene["obstacles"] = nlohmann::json::array();
  for (const auto& [id, spec] : obstacles_) {
    scene["obstacles"].push_back(
        {{"id", id}, {"kind", std::string(to_string(spec.kind))}, {"p", spec.p_world_m}});
  }
  scene["parts"] = nlohmann::json::array();
  for (std::size_t i = 0; i < options_.parts; ++i) {
    scene["parts"].push_back({{"name", "part" + std::to_string(i)}, {"shape", "box"}});
  }
  return scene.dump();
}

std::string FakeSession::robot_json() const {
  return R"({"name":"fake","wheels":4})";
}

Expected<RecordInfo> FakeSession::record(const RecordRequest& request) {
  const std::lock_guard lock(mutex_);
  if (request.start) {
    if (recording_) return Error{"already recording to " + record_file_, "action"};
    recording_ = true;
    record_file_ = request.file.empty() ? "record-1.csv" : request.file;
    record_rows_ = 0;
  } else {
    if (!recording_) return Error{"not recording", "action"};
    recording_ = false;
  }
  return RecordInfo{recording_, record_file_, record_rows_};
}

std::vector<DriveRequest> FakeSession::drives() const {
  const std::lock_guard lock(mutex_);
  return drives_;
}

std::string FakeSession::last_inline_scene() const {
  const std::lock_guard lock(mutex_);
  return inline_scene_;
}

void FakeSession::set_drive_hook(std::function<void(const DriveRequest&)> hook) {
  const std::lock_guard lock(mutex_);
  drive_hook_ = std::move(hook);
}

bool FakeSession::wait_applied(const DriveCommand& command,
                               std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (const auto s = latest(); s && s->command == command) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

}  // namespace wheg::net::testing
