// Scenario files (docs/scenarios.md) -> Scenario, through JsonReader so that every error
// names the JSON path; then the checks that need the robot, the scene and the controller.

#include <algorithm>
#include <climits>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include <wheg/engine/scenario.hpp>
#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/json_document.hpp>
#include <wheg/robot/json_reader.hpp>

namespace wheg::engine {
namespace {

constexpr double kMaxDuration_s = 3600.0;
constexpr int kMaxTrials = 1000;
constexpr std::size_t kMaxTimeline = 10000;

// An optional key that is absent still belongs in the "allowed" list of an unknown-key error.
void mark_known(JsonReader& r, std::string_view key) {
  if (!r.has(key)) r.boolean_or(key, false);
}

std::string path_of(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

// A raw member, for the few places JsonReader has no accessor for (maps with free keys,
// "string or object"). Marks the key as known.
const nlohmann::json* raw(const nlohmann::json& doc, JsonReader& r, std::string_view key) {
  mark_known(r, key);
  if (!doc.is_object()) return nullptr;
  auto it = doc.find(key);
  return it == doc.end() ? nullptr : &*it;
}

std::string format(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

void read_controller(const nlohmann::json& doc, JsonReader& root, Scenario& s) {
  const nlohmann::json* c = raw(doc, root, "controller");
  if (c == nullptr) {
    root.fail("controller", "is required (a name, or {\"name\": ..., \"params\": {...}})");
    return;
  }
  if (c->is_string()) {
    s.controller = root.string("controller");
  } else if (c->is_object()) {
    JsonReader cr = root.object("controller");
    s.controller = cr.string("name");
    const nlohmann::json* params = raw(*c, cr, "params");
    if (params != nullptr) {
      (void)cr.object("params");  // checks that it is an object
      if (params->is_object()) {
        for (const auto& item : params->items()) {
          if (!item.value().is_number()) {
            cr.fail("params." + item.key(), "must be a number");
            break;
          }
          s.params[item.key()] = item.value().get<double>();
        }
      }
    }
    cr.reject_unknown_keys();
  } else {
    root.fail("controller", "must be a controller name or an object {\"name\", \"params\"}");
    return;
  }
  if (root.ok() && s.controller.empty()) root.fail("controller", "must not be empty");
}

void read_start(JsonReader r, StartOverride& start) {
  if (r.has("position_m")) {
    const auto p = r.numbers("position_m", 2, Range::closed(-1000.0, 1000.0));
    start.position_m = std::array<double, 2>{p[0], p[1]};
  } else {
    mark_known(r, "position_m");
  }
  if (r.has("yaw_rad")) {
    start.yaw_rad =
        r.number("yaw_rad", Range::closed(-2.0 * std::numbers::pi, 2.0 * std::numbers::pi));
  } else {
    mark_known(r, "yaw_rad");
  }
  if (r.has("height_m")) {
    start.height_m = r.number("height_m", Range::positive());
  } else {
    mark_known(r, "height_m");
  }
  start.collapsed = r.boolean_or("collapsed", false);
  start.random_outer_hub = r.boolean_or("random_outer_hub", false);
  if (r.has("random_outer_hub_rad")) {
    start.random_outer_hub_rad =
        r.number("random_outer_hub_rad", {0.0, std::numbers::pi, true, false});
    if (r.ok() && start.random_outer_hub) {
      r.fail("random_outer_hub_rad", "cannot be set together with random_outer_hub: true");
    }
  } else {
    mark_known(r, "random_outer_hub_rad");
  }
  if (start.collapsed && start.height_m) {
    r.fail("collapsed", "cannot be true together with height_m (collapsed arcs have no height)");
  }
  r.reject_unknown_keys();
}

void read_timeline(JsonReader& root, Scenario& s) {
  auto entries = root.objects("timeline", 1, kMaxTimeline);
  DriveCommand c{};
  c.v_m_s = 0.0;
  c.w_rad_s = 0.0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    JsonReader& e = entries[i];
    TimelineEntry t;
    t.t_s = e.number("t_s", Range::closed(0.0, kMaxDuration_s));
    c.v_m_s = e.number_or("v_m_s", c.v_m_s, Range::closed(-2.0, 2.0));
    c.w_rad_s = e.number_or("w_rad_s", c.w_rad_s, Range::closed(-5.0, 5.0));
    c.h_m = e.number_or("h_m", c.h_m, Range::positive());
    const std::string mode =
        e.choice_or("mode", std::string(to_string(c.mode)), {"rolling", "legged"});
    c.mode = parse_wheel_mode(mode).value_or(c.mode);
    t.command = c;
    if (i == 0 && e.ok() && t.t_s != 0.0) e.fail("t_s", "the first entry must be at t_s = 0");
    if (i > 0 && e.ok() && !(t.t_s > s.timeline.back().t_s)) {
      e.fail("t_s",
             "must be later than the previous entry's " + format(s.timeline.back().t_s) + " s");
    }
    e.reject_unknown_keys();
    s.timeline.push_back(t);
  }
}

// "turn_window": {"from_s": 4, "to_s": 10}: from_s in [0, duration_s), to_s in
// (from_s, duration_s].
TurnWindow read_turn_window(JsonReader r, double duration_s) {
  TurnWindow w;
  w.from_s = r.number("from_s", {0.0, duration_s, false, true});
  if (r.has("to_s")) {
    w.to_s = r.number("to_s", {w.from_s, duration_s, true, false});
  } else {
    mark_known(r, "to_s");
  }
  w.chord_s = r.number_or("chord_s", w.chord_s, {0.0, 10.0, true, false});
  r.reject_unknown_keys();
  return w;
}

// "climb": {"face_x_m": 0.5, "top_z_m": 0.12, "far_face_x_m": 1.2, "until_s": 23, ...}.
ClimbBlock read_climb(JsonReader r, double duration_s) {
  ClimbBlock b;
  b.face_x_m = r.number("face_x_m", Range::closed(-1000.0, 1000.0));
  b.top_z_m = r.number("top_z_m", Range::closed(-100.0, 100.0));
  b.far_face_x_m = r.number("far_face_x_m", {b.face_x_m, 1000.0, true, false});
  b.start_nose_up_rad = r.number_or("start_nose_up_rad", b.start_nose_up_rad,
                                    {0.0, 0.5 * std::numbers::pi, true, true});
  b.clearance_m = r.number_or("clearance_m", b.clearance_m, Range::closed(0.0, 1.0));
  b.hold_s = r.number_or("hold_s", b.hold_s, Range::closed(0.0, 60.0));
  if (r.has("until_s")) {
    b.until_s = r.number("until_s", {0.0, duration_s, true, false});
  } else {
    mark_known(r, "until_s");
  }
  r.reject_unknown_keys();
  return b;
}

void read_expectations(const nlohmann::json& doc, JsonReader& root, Scenario& s) {
  const nlohmann::json* ex = raw(doc, root, "expect");
  if (ex == nullptr) return;
  if (!ex->is_object()) {
    root.fail("expect", "must be an object {\"metric\": {\"min\"|\"max\"|\"equals\": ...}}");
    return;
  }
  JsonReader er = root.object("expect");
  for (const auto& item : ex->items()) {
    const std::string& metric = item.key();
    const MetricInfo* info = find_metric(metric);
    JsonReader r = er.object(metric);
    if (info == nullptr) {
      std::string known;
      for (const auto& m : metric_catalogue())
        known += (known.empty() ? "" : ", ") + std::string(m.name);
      er.fail(metric, "unknown metric (known: " + known + ")");
      return;
    }
    if (!r.ok()) return;
    Expectation e;
    e.metric = metric;
    e.path = path_of("expect", metric);
    e.why = r.string_or("why", "");
    if (info->kind == MetricKind::per_trial_boolean) {
      e.of = r.choice_or("of", "all", {"all", "any"}) == "any" ? Aggregate::any : Aggregate::all;
      e.equals = r.boolean_or("equals", true);
      if (!item.value().contains("equals")) r.fail("equals", "is required (true or false)");
    } else {
      if (info->kind == MetricKind::per_trial_number) {
        const std::string of = r.choice_or("of", "mean", {"mean", "min", "max", "each"});
        e.of = of == "min"    ? Aggregate::min
               : of == "max"  ? Aggregate::max
               : of == "each" ? Aggregate::each
                              : Aggregate::mean;
      }
      if (r.has("min")) {
        e.min = r.number("min", Range::any());
      } else {
        mark_known(r, "min");
      }
      if (r.has("max")) {
        e.max = r.number("max", Range::any());
      } else {
        mark_known(r, "max");
      }
      r.reject_unknown_keys();
      if (r.ok() && !e.min && !e.max) r.fail("max", "give min, max or both");
      if (r.ok() && e.min && e.max && *e.min > *e.max) {
        r.fail("min", "must not exceed max (" + format(*e.max) + ")");
      }
    }
    r.reject_unknown_keys();
    if (!r.ok()) return;
    s.expectations.push_back(std::move(e));
  }
}

}  // namespace

Expected<Scenario> parse_scenario(std::string_view json_text, std::string name) {
  auto parsed = parse_json_document(json_text);
  if (!parsed) return parsed.error();
  const nlohmann::json& doc = *parsed;
  Scenario s;
  s.name = std::move(name);
  JsonReader root(doc, "");
  s.description = root.string_or("description", "");
  if (doc.is_object() && doc.contains("notes")) {
    (void)root.strings_or("notes");
  } else {
    mark_known(root, "notes");
  }
  s.robot_spec = root.string_or("robot", "");
  s.scene_spec = root.string("scene");
  if (root.ok() && s.scene_spec.empty()) root.fail("scene", "must not be empty");
  if (root.has("fidelity")) {
    s.fidelity = parse_fidelity(root.choice("fidelity", {"articulated", "reduced"}));
  } else {
    mark_known(root, "fidelity");
  }
  if (root.has("physics")) {
    JsonReader physics = root.object("physics");
    s.physics = read_physics_override(physics);
    physics.reject_unknown_keys();
  } else {
    mark_known(root, "physics");
  }
  read_controller(doc, root, s);
  if (root.has("start")) {
    read_start(root.object("start"), s.start);
  } else {
    mark_known(root, "start");
  }
  s.duration_s = root.number("duration_s", {0.0, kMaxDuration_s, true, false});
  s.metrics_from_s =
      root.number_or("metrics_from_s", std::min(1.0, 0.5 * s.duration_s), Range::non_negative());
  if (root.ok() && !(s.metrics_from_s < s.duration_s)) {
    root.fail("metrics_from_s", "must be less than duration_s (" + format(s.duration_s) + " s)");
  }
  s.trials = root.integer_or("trials", 1, 1, kMaxTrials);
  s.seed = static_cast<std::uint64_t>(root.integer_or("seed", 1, 0, INT_MAX));
  read_timeline(root, s);
  if (root.ok() && s.timeline.back().t_s >= s.duration_s) {
    root.fail("timeline[" + std::to_string(s.timeline.size() - 1) + "].t_s",
              "must be before duration_s (" + format(s.duration_s) + " s)");
  }
  if (root.has("goal")) {
    JsonReader g = root.object("goal");
    CrossingGoal goal;
    goal.x_m = g.number("x_m", Range::closed(-1000.0, 1000.0));
    if (g.has("y_max_m")) {
      goal.y_max_m = g.number("y_max_m", Range::positive());
    } else {
      mark_known(g, "y_max_m");
    }
    g.reject_unknown_keys();
    s.goal = goal;
  } else {
    mark_known(root, "goal");
  }
  if (root.has("turn_window") && root.ok()) {
    s.turn_window = read_turn_window(root.object("turn_window"), s.duration_s);
  } else {
    mark_known(root, "turn_window");
  }
  if (root.has("climb") && root.ok()) {
    s.climb = read_climb(root.object("climb"), s.duration_s);
  } else {
    mark_known(root, "climb");
  }
  const bool turns = std::any_of(s.timeline.begin(), s.timeline.end(),
                                 [](const TimelineEntry& t) { return t.command.w_rad_s != 0.0; });
  const std::string variance =
      root.choice_or("variance", turns ? "about_mean" : "about_y0", {"about_y0", "about_mean"});
  s.variance =
      variance == "about_mean" ? VarianceReference::about_mean : VarianceReference::about_y0;

  const bool listed = doc.is_object() && doc.contains("metrics");
  const auto metric_names = root.strings_or("metrics");
  if (!listed) mark_known(root, "metrics");
  for (std::size_t i = 0; i < metric_names.size() && root.ok(); ++i) {
    const MetricInfo* info = find_metric(metric_names[i]);
    const std::string at = "metrics[" + std::to_string(i) + "]";
    if (info == nullptr) {
      std::string known;
      for (const auto& m : metric_catalogue())
        known += (known.empty() ? "" : ", ") + std::string(m.name);
      root.fail(at, "unknown metric \"" + metric_names[i] + "\" (known: " + known + ")");
    }
  }
  read_expectations(doc, root, s);
  root.reject_unknown_keys();
  if (auto st = root.status(); !st) return st.error();

  // The metric list: the file's (plus whatever an expectation needs), else every metric that
  // applies to this scenario.
  auto needs_goal = [](std::string_view m) {
    return m == "obstacle_crossed" || m == "obstacle_crossed_fraction";
  };
  auto needs_turn = [](std::string_view m) { return m.starts_with("turn_"); };
  auto needs_climb = [](std::string_view m) { return m.starts_with("climb_"); };
  // The section a metric needs and does not have, or "".
  auto missing = [&](std::string_view m) -> std::string {
    if (needs_goal(m) && !s.goal)
      return "needs a \"goal\": {\"x_m\": ...} to decide what crossing means";
    if (needs_turn(m) && !s.turn_window) return "needs a \"turn_window\": {\"from_s\": ...}";
    if (needs_climb(m) && !s.climb) {
      return "needs a \"climb\": {\"face_x_m\", \"top_z_m\", \"far_face_x_m\"}";
    }
    return "";
  };
  if (listed) {
    s.metrics = metric_names;
  } else {
    for (const auto& m : metric_catalogue()) {
      if (!missing(m.name).empty()) continue;
      s.metrics.emplace_back(m.name);
    }
  }
  for (const auto& e : s.expectations) {
    if (std::find(s.metrics.begin(), s.metrics.end(), e.metric) == s.metrics.end()) {
      s.metrics.push_back(e.metric);
    }
  }
  for (std::size_t i = 0; i < s.metrics.size(); ++i) {
    if (const std::string why = missing(s.metrics[i]); !why.empty()) {
      const auto it = std::find_if(s.expectations.begin(), s.expectations.end(),
                                   [&](const Expectation& e) { return e.metric == s.metrics[i]; });
      return Error{why,
                   it != s.expectations.end() ? it->path : "metrics[" + std::to_string(i) + "]"};
    }
  }
  // Report order: the catalogue's.
  std::vector<std::string> ordered;
  for (const auto& m : metric_catalogue()) {
    if (std::find(s.metrics.begin(), s.metrics.end(), m.name) != s.metrics.end()) {
      ordered.emplace_back(m.name);
    }
  }
  s.metrics = std::move(ordered);
  return s;
}

Expected<Scenario> load_scenario(const std::filesystem::path& file) {
  auto text = read_text_file(file, "scenario file");
  if (!text) return text.error();
  auto s = parse_scenario(*text, file.stem().string());
  if (!s) return Error{s.error().message, file.string() + ": " + s.error().field};
  s.value().file = file;
  s.value().group = file.parent_path().filename().string();
  return s;
}

DriveCommand command_at(const Scenario& scenario, double t_s) {
  DriveCommand c = scenario.timeline.front().command;
  for (const auto& e : scenario.timeline) {
    if (e.t_s <= t_s + 1e-9) c = e.command;
  }
  return c;
}

std::uint64_t trial_seed(std::uint64_t scenario_seed, int trial_index) {
  // splitmix64 of the scenario seed, mixed again with the trial index.
  auto mix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  return mix(mix(scenario_seed) ^ static_cast<std::uint64_t>(trial_index));
}

namespace {

// `spec` relative to the scenario's folder when it looks like a path and exists there.
std::string relative_to(const Scenario& s, const std::string& spec) {
  const bool looks_like_path =
      spec.find('/') != std::string::npos || spec.find(".json") != std::string::npos;
  if (!looks_like_path || s.file.empty() || std::filesystem::path(spec).is_absolute()) return spec;
  std::error_code ec;
  const auto candidate = s.file.parent_path() / spec;
  return std::filesystem::is_regular_file(candidate, ec) ? candidate.string() : spec;
}

std::string where(const Scenario& s) {
  return s.file.empty() ? s.name : s.file.string();
}

Error in_file(const Scenario& s, const std::string& field, const std::string& message) {
  return Error{message, where(s) + ": " + field};
}

Expected<RobotDescription> resolve_robot(const Scenario& s, const std::filesystem::path& assets) {
  if (s.robot_spec.empty()) return default_robot_description();
  const std::string spec = relative_to(s, s.robot_spec);
  std::error_code ec;
  std::filesystem::path file;
  if (std::filesystem::is_regular_file(spec, ec)) {
    file = spec;
  } else {
    const auto candidate = assets / "robots" / (spec + ".json");
    if (spec.find('/') == std::string::npos && std::filesystem::is_regular_file(candidate, ec)) {
      file = candidate;
    } else {
      std::string known;
      for (const auto& e : std::filesystem::directory_iterator(assets / "robots", ec)) {
        if (e.path().extension() == ".json")
          known += (known.empty() ? "" : ", ") + e.path().stem().string();
      }
      return in_file(s, "robot",
                     "no such file, and no robot named \"" + s.robot_spec + "\"" +
                         (known.empty() ? std::string() : " (known: " + known + ")"));
    }
  }
  auto robot = load_robot_description(file);
  if (!robot) return in_file(s, "robot", robot.error().describe());
  return robot;
}

}  // namespace

Expected<PreparedScenario> prepare_scenario(const Scenario& scenario, const PrepareOptions& options,
                                            const ControllerFactory& factory) {
  PreparedScenario p;
  p.scenario = scenario;
  Scenario& s = p.scenario;
  if (options.trials) s.trials = *options.trials;
  if (options.seed) s.seed = *options.seed;

  auto robot = resolve_robot(s, options.asset_dir);
  if (!robot) return robot.error();
  p.robot = std::move(robot).value();

  auto scene_file = resolve_scene(options.asset_dir, relative_to(s, s.scene_spec));
  if (!scene_file) return in_file(s, "scene", scene_file.error().describe());
  auto scene = load_scene(*scene_file);
  if (!scene) return in_file(s, "scene", scene.error().describe());
  p.scene = std::move(scene).value();
  p.scene.physics = s.physics.applied_to(p.scene.physics);
  p.fidelity = options.fidelity.value_or(
      s.fidelity.value_or(p.scene.fidelity.value_or(Fidelity::articulated)));

  // Heights every wheel reaches: the intersection of the wheels' ranges (the controllers
  // refuse anything else, in both modes).
  double h_min = 0.0;
  double h_max = 1e9;
  for (const auto& w : p.robot.wheels) {
    const auto r = kin::height_range(w.four_bar, w.n_arcs);
    h_min = std::max(h_min, r.min_m);
    h_max = std::min(h_max, r.max_m);
  }
  const std::string range_text = "[" + format(h_min) + ", " + format(h_max) + "] m";
  for (std::size_t i = 0; i < s.timeline.size(); ++i) {
    const double h = s.timeline[i].command.h_m;
    if (!(h >= h_min && h <= h_max)) {
      return in_file(s, "timeline[" + std::to_string(i) + "].h_m",
                     "h = " + format(h) + " m is out of the robot's height range " + range_text +
                         " (robot " + p.robot.name + ")");
    }
  }
  const RobotStart& scene_start = p.scene.start;
  const std::optional<double> start_h =
      s.start.collapsed ? std::nullopt
                        : (s.start.height_m ? s.start.height_m : scene_start.height_m);
  if (start_h && !(*start_h >= h_min && *start_h <= h_max)) {
    return in_file(
        s, s.start.height_m ? "start.height_m" : "scene",
        "start height " + format(*start_h) + " m is out of the robot's height range " + range_text);
  }

  // The controller: installed, accepts its parameters, accepts every command.
  if (!factory) return in_file(s, "controller", "no controller factory (internal)");
  if (!(options.control_period_s > 0.0 && options.control_period_s <= 1.0)) {
    return in_file(
        s, "control_period_s",
        "the control period must be in (0, 1] s, got " + format(options.control_period_s));
  }
  auto ctl = factory(s.controller, s.params, p.robot);
  if (!ctl) {
    const Error& e = ctl.error();
    if (e.code == "unknown_name" || e.code == "out_of_range" || e.code == "bad_parameter") {
      // validate_param names "params.<name>": the file's path to it is controller.params.<name>.
      const bool named = e.field.rfind("params.", 0) == 0;
      return in_file(s, named ? "controller." + e.field : "controller.params", e.message);
    }
    return in_file(s, "controller", e.describe());
  }
  Controller& c = **ctl;
  RobotState state;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    state.hubs[inner_hub(w)].pos_rad = kin::rolling_offset_rad(p.robot.wheels[w].four_bar);
  }
  if (auto st = c.reset(trial_seed(s.seed, 0), state); !st) {
    return in_file(s, "controller", st.error().describe());
  }
  HubTargets targets;
  for (std::size_t i = 0; i < s.timeline.size(); ++i) {
    const ControllerInput input{options.control_period_s, s.timeline[i].command, state};
    if (auto st = c.update(input, targets); !st) {
      return in_file(s, "timeline[" + std::to_string(i) + "]",
                     "refused by controller " + s.controller + ": " + st.error().describe());
    }
  }
  return p;
}

Expected<std::vector<std::filesystem::path>> scenario_files(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return std::vector<std::filesystem::path>{path};
  if (!std::filesystem::is_directory(path, ec)) {
    return Error{"no such scenario file or folder", path.string()};
  }
  std::vector<std::filesystem::path> files;
  for (auto it = std::filesystem::recursive_directory_iterator(path, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec) && it->path().extension() == ".json") files.push_back(it->path());
  }
  if (ec) return Error{"cannot list: " + ec.message(), path.string()};
  std::sort(files.begin(), files.end());
  if (files.empty()) return Error{"holds no *.json scenario file", path.string()};
  return files;
}

}  // namespace wheg::engine
