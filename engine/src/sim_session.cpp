// The simulation's SessionBackend: what reset, pause and scene changes mean for a
// simulated world (the SessionRunner in core does the rest).

#include <algorithm>
#include <cctype>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/scene_document.hpp>
#include <wheg/engine/sim_backend.hpp>
#include <wheg/engine/sim_session.hpp>
#include <wheg/robot/session_config.hpp>

namespace wheg::engine {
namespace {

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

// The same caps as scene_reader.cpp's, for spawns (docs/security.md).
constexpr std::size_t kMaxObstacles = 256;
constexpr long long kMaxRocks = 500;
constexpr std::size_t kMaxPlainName = 64;

// A scene or mesh name over the API: [A-Za-z0-9_-]{1,64}, for a mesh with one extension
// ("ramp.obj"). Never a path, so nothing outside the asset folders can be named.
bool plain_name(std::string_view name, bool extension) {
  const auto dot = extension ? name.find('.') : std::string_view::npos;
  const std::string_view stem = name.substr(0, dot);
  const auto ok = [](std::string_view part) {
    return !part.empty() && part.size() <= kMaxPlainName &&
           std::all_of(part.begin(), part.end(), [](unsigned char c) {
             return std::isalnum(c) != 0 || c == '_' || c == '-';
           });
  };
  if (!ok(stem)) return false;
  if (dot == std::string_view::npos) return true;
  const std::string_view ext = name.substr(dot + 1);
  return ext.size() <= 8 && ok(ext);
}

// A scene of the asset scenes folder by name. Paths are refused before the file system is
// asked, so the answer never depends on what exists elsewhere; parse errors do not quote
// the file.
Expected<Scene> scene_by_name(const std::filesystem::path& asset_dir, const std::string& name) {
  if (!plain_name(name, false)) {
    return Error{
        "a scene name of the scenes folder (get scenes lists them): 1 to 64 letters, "
        "digits, '_' or '-'; paths are not accepted here",
        "name", "bad_value"};
  }
  const auto file = asset_dir / "scenes" / (name + ".json");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return Error{"no scene named '" + name + "' (get scenes lists them)", "name", "unknown_name"};
  }
  auto scene = load_scene(file);
  if (!scene && scene.error().field.ends_with("(document)")) {
    return Error{"the scene file '" + name + "' is not valid JSON", "name"};
  }
  if (!scene) return Error{scene.error().message, "scene." + scene.error().field};
  return scene;
}

// An inline scene document: its meshes only by name, from the asset meshes folder.
Expected<Scene> inline_scene(const std::filesystem::path& asset_dir, const std::string& text) {
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_object() && doc.contains("obstacles") && doc["obstacles"].is_array()) {
    const auto& obstacles = doc["obstacles"];
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const auto& o = obstacles[i];
      if (!o.is_object() || o.value("type", "") != "mesh" || !o.contains("file")) continue;
      const auto& file = o["file"];
      if (!file.is_string() || !plain_name(file.get<std::string>(), true)) {
        return Error{
            "a mesh of the meshes folder by name (\"ramp.obj\"): 1 to 64 letters, "
            "digits, '_' or '-' and an extension; paths are not accepted here",
            "scene.obstacles[" + std::to_string(i) + "].file", "bad_value"};
      }
    }
  }
  auto scene = parse_scene(text, asset_dir / "meshes");
  if (!scene) return Error{scene.error().message, "scene." + scene.error().field};
  return scene;
}

long long rock_count(const Scene& scene) {
  long long n = 0;
  for (const auto& o : scene.obstacles) n += o.kind == engine::ObstacleKind::rocks ? o.count : 0;
  return n;
}

// Why one more obstacle would pass the caps, or nothing.
std::optional<Error> spawn_refused(const Scene& scene, const wheg::ObstacleSpec& spec) {
  if (scene.obstacles.size() >= kMaxObstacles) {
    return Error{"the scene has " + std::to_string(scene.obstacles.size()) +
                     " obstacles, the most it may have (" + std::to_string(kMaxObstacles) +
                     "); remove some first",
                 "kind", "out_of_range"};
  }
  if (spec.kind == wheg::ObstacleKind::rock && rock_count(scene) >= kMaxRocks) {
    return Error{"the scene has " + std::to_string(rock_count(scene)) +
                     " rocks, the most it may have (" + std::to_string(kMaxRocks) + ")",
                 "kind", "out_of_range"};
  }
  return std::nullopt;
}

void label_obstacles(Scene& scene) {
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    if (scene.obstacles[i].label.empty()) scene.obstacles[i].label = "scene" + std::to_string(i);
  }
}

class SimSessionBackend final : public SessionBackend, public SimulationControl {
 public:
  explicit SimSessionBackend(SimSessionConfig config) : config_(std::move(config)) {}

  // Before the runner exists: the first world, so that a bad scene fails create().
  Status build_first() {
    label_obstacles(config_.scene);
    return rebuild(config_.scene, std::nullopt);
  }

  SessionPolicy policy() const override { return {}; }
  void attach(SessionHost& host) override { host_ = &host; }
  Backend& backend() override { return *sim_; }

  std::string scene_name() const override {
    std::lock_guard lock(mutex_);
    return scene_name_;
  }
  std::string scene_json() const override {
    std::lock_guard lock(mutex_);
    return scene_json_;
  }
  std::uint64_t scene_revision() const override {
    std::lock_guard lock(mutex_);
    return scene_revision_;
  }

  void describe(const TickRecord& /*last*/, const RobotState& /*state*/, Snapshot& snap) override {
    const World* world = sim_->world();
    if (world == nullptr) return;
    world->part_poses(poses_);
    snap.parts.reserve(poses_.size());
    for (const auto& p : poses_) snap.parts.push_back(PartPose{p.p_m, p.q});
    const auto& contacts = world->arc_contacts();
    const auto n_arcs = static_cast<std::size_t>(config_.robot.wheels[0].n_arcs);
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      if (contacts[i].contacts == 0) continue;
      wheg::ArcContact c;
      c.wheel = static_cast<std::uint32_t>(i / n_arcs);
      c.arc = static_cast<std::uint32_t>(i % n_arcs);
      c.force_world_n = contacts[i].f_world_n;
      snap.contacts.push_back(c);
    }
  }

  Status reset(std::uint64_t seed) override {
    config_.session.seed = seed;
    return rebuild(scene_, std::nullopt);
  }

  SimulationControl* simulation() override { return this; }

  // ---- SimulationControl ----

  std::vector<std::string> scenes() const override { return scene_names(config_.asset_dir); }

  Status load_scene(const SceneSource& source) override {
    Expected<Scene> scene = source.inline_json.empty()
                                ? scene_by_name(config_.asset_dir, source.name)
                                : inline_scene(config_.asset_dir, source.inline_json);
    if (!scene) return scene.error();
    Scene s = std::move(scene).value();
    label_obstacles(s);
    auto status = host_->run_on_loop(
        [this, s = std::move(s)]() mutable { return rebuild_and_restart(std::move(s), false); });
    if (status)
      host_->publish(EventKind::scene, "scene_loaded", "session", "scene " + scene_name());
    return status;
  }

  Expected<std::string> spawn(const wheg::ObstacleSpec& spec) override {
    std::string id;
    auto s = host_->run_on_loop([this, &spec, &id] {
      if (auto refused = spawn_refused(scene_, spec)) return Status(*refused);
      id = "obs" + std::to_string(next_obstacle_++);
      Scene scene = scene_;
      scene.obstacles.push_back(obstacle_from_request(spec, id));
      // ODE geometry is fixed at build time: the world is rebuilt around the robot's
      // current pose (its velocities restart from rest).
      return rebuild_and_restart(std::move(scene), true);
    });
    if (!s) return s.error();
    host_->publish(EventKind::scene, "obstacle_spawned", "session", "spawned " + id);
    return id;
  }

  Status remove(std::string_view obstacle_id) override {
    const std::string id(obstacle_id);
    auto s = host_->run_on_loop([this, id] {
      Scene scene = scene_;
      const auto before = scene.obstacles.size();
      std::erase_if(scene.obstacles, [&](const engine::ObstacleSpec& o) { return o.label == id; });
      if (scene.obstacles.size() == before) {
        return Status(Error{"no obstacle with that id in the scene", "obstacle", "unknown_name"});
      }
      return rebuild_and_restart(std::move(scene), true);
    });
    if (s) host_->publish(EventKind::scene, "obstacle_removed", "session", "removed " + id);
    return s;
  }

 private:
  // Loop thread. The robot where it stands now, for a world rebuilt around it.
  RobotStart here(const Scene& scene) const {
    const TickRecord& last = host_->last_tick();
    const auto& st = last.state;
    RobotStart start = scene.start;
    start.position_m = {st.body_pose.p_world_body_m[0], st.body_pose.p_world_body_m[1]};
    start.yaw_rad = math::yaw_rad(st.body_pose.q_world_body);
    if (last.command.mode == WheelMode::legged) start.height_m = last.command.h_m;
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      start.outer_hub_rad[w] = st.hubs[outer_hub(w)].pos_rad;
    }
    return start;
  }

  // Builds the world of `scene` (checked by building it once) and installs it; the old
  // world stays when the new one fails.
  Status rebuild(Scene scene, std::optional<RobotStart> start) {
    SimOptions options;
    options.world.fidelity =
        config_.fidelity.value_or(scene.fidelity.value_or(Fidelity::articulated));
    options.world.seed = config_.session.seed;
    options.world.start = std::move(start);
    options.record_poses = false;
    auto sim = std::make_unique<SimBackend>(config_.robot, scene, options);
    if (auto s = sim->configure(); !s) return s;
    sim_ = std::move(sim);
    scene_ = std::move(scene);
    std::lock_guard lock(mutex_);
    scene_name_ = scene_.name;
    ++scene_revision_;
    scene_json_ = scene_document(*sim_->world(), scene_revision_, 256);
    return {};
  }

  Status rebuild_and_restart(Scene scene, bool keep_pose) {
    std::optional<RobotStart> start;
    if (keep_pose) start = here(scene);
    if (auto s = rebuild(std::move(scene), start); !s) return s;
    return host_->restart_loop();
  }

  SimSessionConfig config_;
  SessionHost* host_ = nullptr;
  // Loop thread.
  Scene scene_;
  std::unique_ptr<SimBackend> sim_;
  std::vector<Pose> poses_;
  std::uint64_t next_obstacle_ = 1;
  // Any thread, under mutex_.
  mutable std::mutex mutex_;
  std::string scene_name_;
  std::string scene_json_;
  std::uint64_t scene_revision_ = 1;
};

}  // namespace

Expected<std::unique_ptr<SessionRunner>> make_sim_session(SimSessionConfig config,
                                                          ControllerCatalog catalog) {
  SessionRunnerConfig runner = session_runner_config(config.robot, config.session);
  auto backend = std::make_unique<SimSessionBackend>(std::move(config));
  if (auto s = backend->build_first(); !s) return s.error();
  return SessionRunner::create(std::move(runner), std::move(catalog), std::move(backend));
}

}  // namespace wheg::engine
