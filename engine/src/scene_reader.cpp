// Scene files (docs/scenes.md) -> Scene, through JsonReader so that every error names the
// JSON path and the allowed range.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include <wheg/engine/physics_override.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/robot/json_document.hpp>
#include <wheg/robot/json_reader.hpp>

namespace wheg::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kMaxSamples = 4'000'000;  // heightfield grid points
// Caps that keep the 50 Hz loop in real time with room to spare on one shared core
// (docs/security.md has the measurements): 500 rocks ran at 4x real time, 1000 at 1.9x and
// 2000 at 0.9x; 500 boxes at 5x; a 100k-triangle mesh at 11x, loaded in about 0.5 s.
constexpr std::size_t kMaxSceneBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxObstacles = 256;
constexpr long long kMaxRocks = 500;
constexpr std::size_t kMaxMeshTriangles = 100'000;
constexpr std::uintmax_t kMaxMeshBytes = std::uintmax_t{64} << 20;

std::array<double, 2> pair(JsonReader& r, std::string_view key, Range range) {
  const auto v = r.numbers(key, 2, range);
  return v.size() == 2 ? std::array<double, 2>{v[0], v[1]} : std::array<double, 2>{0.0, 0.0};
}

// An optional key that is absent still belongs in the "allowed" list of an unknown-key error.
void mark_known(JsonReader& r, std::string_view key) {
  if (!r.has(key)) r.boolean_or(key, false);
}

std::array<double, 2> pair_or(JsonReader& r, std::string_view key, std::array<double, 2> fallback,
                              Range range) {
  if (!r.has(key)) {
    mark_known(r, key);
    return fallback;
  }
  return pair(r, key, range);
}

PhysicsParams read_physics(JsonReader r) {
  const PhysicsOverride o = read_physics_override(r);
  r.reject_unknown_keys();
  return o.applied_to(PhysicsParams{});
}

ContactParams read_contact(JsonReader r) {
  ContactParams c;
  c.friction = r.number_or("friction", c.friction, Range::closed(0.0, 10.0));
  c.soft_erp = r.number_or("soft_erp", c.soft_erp, Range::closed(0.0, 1.0));
  c.soft_cfm = r.number_or("soft_cfm", c.soft_cfm, Range::closed(0.0, 1.0));
  c.max_contacts_per_pair = r.integer_or("max_contacts_per_pair", c.max_contacts_per_pair, 1, 16);
  c.dedup_distance_m =
      r.number_or("dedup_distance_m", c.dedup_distance_m, Range::closed(0.0, 0.05));
  c.surface_layer_m = r.number_or("surface_layer_m", c.surface_layer_m, Range::closed(0.0, 0.01));
  r.reject_unknown_keys();
  return c;
}

Vec3 triple_or(JsonReader& r, std::string_view key, Vec3 fallback, Range range) {
  if (!r.has(key)) {
    mark_known(r, key);
    return fallback;
  }
  const auto v = r.numbers(key, 3, range);
  return v.size() == 3 ? Vec3{v[0], v[1], v[2]} : fallback;
}

// Webots' UnevenTerrain fields, with Webots' defaults. Seeds <= 0 are refused: Webots takes
// the clock for them, so no run could be repeated.
void read_webots_uneven(JsonReader& r, TerrainSpec& t) {
  t.kind = TerrainKind::webots_uneven;
  t.seed = static_cast<std::uint64_t>(r.integer_or("seed", 1, 1, 2'147'483'647));
  const Vec3 size = triple_or(r, "size_m", {50.0, 50.0, 5.0}, {0.0, 1000.0, true, false});
  t.size_m = {size[0], size[1]};
  t.height_scale_m = size[2];
  if (r.ok() && size[2] > 10.0) {
    r.fail("size_m[2]",
           "the height scale must be in (0, 10] (got " + nlohmann::json(size[2]).dump() + ")");
  }
  // Webots writes no grid for fewer than 3 points; 2000 x 2000 is the sample cap.
  t.grid_points = {r.integer_or("x_dimension", 50, 3, 2000),
                   r.integer_or("y_dimension", 50, 3, 2000)};
  // Webots resets 10 and more to its default; 9 keeps its table look-ups in range.
  t.octaves = r.integer_or("octaves", 3, 1, 9);
  t.translation_m = triple_or(r, "translation_m", {0.0, 0.0, 0.0}, Range::closed(-1e4, 1e4));
  t.centre_m = {t.translation_m[0], t.translation_m[1]};
}

TerrainSpec read_terrain(JsonReader r) {
  TerrainSpec t;
  const std::string type = r.choice_or("type", "flat", {"flat", "fbm", "webots_uneven"});
  t.friction = r.number_or("friction", -1.0, Range::closed(0.0, 10.0));
  if (type == "flat") {
    t.kind = TerrainKind::flat;
    r.reject_unknown_keys();
    return t;
  }
  if (type == "webots_uneven") {
    read_webots_uneven(r, t);
    r.reject_unknown_keys();
    return t;
  }
  t.kind = TerrainKind::fbm;
  t.seed = static_cast<std::uint64_t>(r.integer_or("seed", 1, 0, 2'000'000'000));
  t.size_m = pair_or(r, "size_m", t.size_m, {0.0, 1000.0, true, false});
  t.centre_m = pair_or(r, "centre_m", t.centre_m, Range::closed(-1e4, 1e4));
  t.resolution_m = r.number_or("resolution_m", t.resolution_m, Range::closed(0.002, 1.0));
  t.height_m = r.number_or("height_m", t.height_m, Range::closed(0.0, 2.0));
  t.feature_m = pair_or(r, "feature_m", t.feature_m, {0.0, 1000.0, true, false});
  t.octaves = r.integer_or("octaves", t.octaves, 1, 10);
  if (r.ok()) {
    const double n = (t.size_m[0] / t.resolution_m + 2.0) * (t.size_m[1] / t.resolution_m + 2.0);
    if (n > static_cast<double>(kMaxSamples)) {
      r.fail("resolution_m", "gives " + std::to_string(static_cast<long long>(n)) +
                                 " grid points; at most " + std::to_string(kMaxSamples) +
                                 " (coarser, or a smaller size_m)");
    }
  }
  r.reject_unknown_keys();
  return t;
}

// Triangles of an OBJ (faces fanned) or STL (ASCII facets, or the binary header's count).
std::optional<std::size_t> count_triangles(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string ext = file.extension().string();
  std::size_t triangles = 0;
  std::string line;
  if (ext == ".obj" || ext == ".OBJ") {
    while (std::getline(in, line)) {
      if (line.size() < 2 || line[0] != 'f' || (line[1] != ' ' && line[1] != '\t')) continue;
      std::istringstream words(line.substr(1));
      std::size_t corners = 0;
      for (std::string w; words >> w;) ++corners;
      if (corners >= 3) triangles += corners - 2;
    }
    return triangles;
  }
  if (ext != ".stl" && ext != ".STL") return std::nullopt;
  std::array<char, 84> head{};
  in.read(head.data(), head.size());
  const bool ascii = std::string_view(head.data(), 5) == "solid" &&
                     std::string_view(head.data(), head.size()).find("facet") != std::string::npos;
  if (!ascii && in.gcount() == 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, sizeof n);
    return n;
  }
  in.clear();
  in.seekg(0);
  while (std::getline(in, line)) {
    if (line.find("facet normal") != std::string::npos) ++triangles;
  }
  return triangles;
}

void check_mesh(JsonReader& r, const std::filesystem::path& path, std::size_t& triangles) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec || bytes > kMaxMeshBytes) {
    r.fail("file", "mesh files are limited to " + std::to_string(kMaxMeshBytes) + " bytes");
    return;
  }
  const auto n = count_triangles(path);
  if (!n) {
    r.fail("file", "must be an .obj or .stl mesh (their triangles are counted against the cap)");
    return;
  }
  triangles += *n;
  if (triangles > kMaxMeshTriangles) {
    r.fail("file", "the scene's meshes have " + std::to_string(triangles) + " triangles; at most " +
                       std::to_string(kMaxMeshTriangles));
  }
}

ObstacleSpec read_obstacle(JsonReader r, const std::filesystem::path& base_dir,
                           std::size_t& triangles) {
  ObstacleSpec o;
  const std::string type = r.choice("type", {"box", "pipe", "rocks", "mesh"});
  o.label = r.string_or("label", type);
  o.friction = r.number_or("friction", -1.0, Range::closed(0.0, 10.0));
  if (type == "box") {
    o.kind = ObstacleKind::box;
    o.position_m = pair(r, "position_m", Range::closed(-1e4, 1e4));
    const auto size = r.numbers("size_m", 3, {0.0, 100.0, true, false});
    if (size.size() == 3) o.size_m = {size[0], size[1], size[2]};
    o.base_z_m = r.number_or("base_z_m", 0.0, Range::closed(-100.0, 100.0));
    o.yaw_rad = kDeg * r.number_or("yaw_deg", 0.0, Range::closed(-360.0, 360.0));
  } else if (type == "pipe") {
    o.kind = ObstacleKind::pipe;
    o.position_m = pair(r, "position_m", Range::closed(-1e4, 1e4));
    o.diameter_m = r.number("diameter_m", {0.0, 10.0, true, false});
    o.length_m = r.number_or("length_m", o.length_m, {0.0, 1000.0, true, false});
    o.base_z_m = r.number_or("base_z_m", 0.0, Range::closed(-100.0, 100.0));
    o.yaw_rad = kDeg * r.number_or("yaw_deg", 0.0, Range::closed(-360.0, 360.0));
  } else if (type == "rocks") {
    o.kind = ObstacleKind::rocks;
    o.seed = static_cast<std::uint64_t>(r.integer_or("seed", 1, 0, 2'000'000'000));
    o.count = r.integer_or("count", o.count, 0, 500);
    o.area_min_m = pair(r, "area_min_m", Range::closed(-1e4, 1e4));
    o.area_max_m = pair(r, "area_max_m", Range::closed(-1e4, 1e4));
    o.rock_size_m = pair_or(r, "size_m", o.rock_size_m, {0.0, 5.0, true, false});
    o.embed = r.number_or("embed", o.embed, {0.0, 1.0, false, true});
    if (r.ok()) {
      if (!(o.area_min_m[0] < o.area_max_m[0] && o.area_min_m[1] < o.area_max_m[1])) {
        r.fail("area_max_m", "must exceed area_min_m along x and y");
      } else if (o.rock_size_m[0] > o.rock_size_m[1]) {
        r.fail("size_m", "must be [smallest, largest] diameter");
      }
    }
  } else if (type == "mesh") {
    o.kind = ObstacleKind::mesh;
    const std::string file = r.string("file");
    std::filesystem::path path(file);
    if (path.is_relative()) path = base_dir / path;
    std::error_code ec;
    if (r.ok() && !std::filesystem::is_regular_file(path, ec)) {
      r.fail("file", "no such mesh file: " + file);
    }
    if (r.ok()) check_mesh(r, path, triangles);
    o.file = path.lexically_normal();
    o.scale = r.number_or("scale", 1.0, {0.0, 1e4, true, false});
    o.position_m = pair_or(r, "position_m", {0.0, 0.0}, Range::closed(-1e4, 1e4));
    o.base_z_m = r.number_or("base_z_m", 0.0, Range::closed(-100.0, 100.0));
    o.yaw_rad = kDeg * r.number_or("yaw_deg", 0.0, Range::closed(-360.0, 360.0));
    o.y_up = r.boolean_or("y_up", false);
  }
  r.reject_unknown_keys();
  return o;
}

RobotStart read_start(JsonReader r) {
  RobotStart s;
  s.position_m = pair_or(r, "position_m", s.position_m, Range::closed(-1e4, 1e4));
  s.yaw_rad = kDeg * r.number_or("yaw_deg", 0.0, Range::closed(-360.0, 360.0));
  mark_known(r, "height_m");
  mark_known(r, "outer_hub_deg");
  if (r.has("height_m")) s.height_m = r.number("height_m", {0.0, 1.0, true, false});
  if (r.has("outer_hub_deg")) {
    const auto v = r.numbers("outer_hub_deg", 4, Range::closed(-360.0, 360.0));
    for (std::size_t i = 0; i < v.size() && i < 4; ++i) s.outer_hub_rad[i] = kDeg * v[i];
  }
  r.reject_unknown_keys();
  return s;
}

}  // namespace

std::string_view to_string(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::box:
      return "box";
    case ObstacleKind::pipe:
      return "pipe";
    case ObstacleKind::rocks:
      return "rocks";
    case ObstacleKind::mesh:
      return "mesh";
  }
  return "unknown";
}

Expected<Scene> parse_scene(std::string_view json_text, const std::filesystem::path& base_dir) {
  if (json_text.size() > kMaxSceneBytes) {
    return Error{"the scene document has " + std::to_string(json_text.size()) + " bytes; at most " +
                     std::to_string(kMaxSceneBytes),
                 "(document)"};
  }
  auto doc = parse_json_document(json_text);
  if (!doc) return doc.error();
  JsonReader root(*doc, "");
  Scene scene;
  scene.name = root.string("name");
  scene.summary = root.string_or("summary", "");
  for (const char* key : {"fidelity", "physics", "contact", "terrain", "obstacles", "start"}) {
    mark_known(root, key);
  }
  if (root.has("fidelity")) {
    scene.fidelity = parse_fidelity(root.choice("fidelity", {"articulated", "reduced"}));
  }
  if (root.has("physics")) scene.physics = read_physics(root.object("physics"));
  if (root.has("contact")) scene.contact = read_contact(root.object("contact"));
  if (root.has("terrain")) scene.terrain = read_terrain(root.object("terrain"));
  if (root.has("obstacles")) {
    std::size_t triangles = 0;
    for (auto& o : root.objects("obstacles", 0, kMaxObstacles)) {
      scene.obstacles.push_back(read_obstacle(std::move(o), base_dir, triangles));
    }
    long long rocks = 0;
    for (const auto& o : scene.obstacles) rocks += o.kind == ObstacleKind::rocks ? o.count : 0;
    if (rocks > kMaxRocks) {
      root.fail("obstacles", "the rocks entries have " + std::to_string(rocks) +
                                 " rocks in all; at most " + std::to_string(kMaxRocks));
    }
  }
  if (root.has("start")) scene.start = read_start(root.object("start"));
  if (root.ok() && scene.terrain.kind != TerrainKind::flat) {
    const auto& t = scene.terrain;
    const auto& p = scene.start.position_m;
    // Half a metre of terrain around the start: the wheels and the settling need it.
    const double margin = 0.5;
    if (std::fabs(p[0] - t.centre_m[0]) > 0.5 * t.size_m[0] - margin ||
        std::fabs(p[1] - t.centre_m[1]) > 0.5 * t.size_m[1] - margin) {
      root.fail("start", "position_m must lie on the terrain, 0.5 m inside its edge");
    }
  }
  root.reject_unknown_keys();
  if (auto s = root.status(); !s) return s.error();
  return scene;
}

Expected<Scene> load_scene(const std::filesystem::path& file) {
  std::error_code ec;
  if (const auto bytes = std::filesystem::file_size(file, ec); !ec && bytes > kMaxSceneBytes) {
    return Error{"the scene file has " + std::to_string(bytes) + " bytes; at most " +
                     std::to_string(kMaxSceneBytes),
                 file.filename().string()};
  }
  auto text = read_text_file(file, "scene file");
  if (!text) return text.error();
  auto scene = parse_scene(*text, file.parent_path());
  if (!scene) {
    return Error{scene.error().message, file.filename().string() + ": " + scene.error().field};
  }
  scene.value().source = file;
  return scene;
}

std::vector<std::string> scene_names(const std::filesystem::path& asset_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(asset_dir / "scenes", ec)) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Expected<std::filesystem::path> resolve_scene(const std::filesystem::path& asset_dir,
                                              const std::string& spec) {
  std::error_code ec;
  if (spec.empty()) return Error{"is empty: give a scene name or a file", "scene"};
  if (std::filesystem::is_regular_file(spec, ec)) return std::filesystem::path(spec);
  const bool looks_like_path =
      spec.find('/') != std::string::npos || spec.find(".json") != std::string::npos;
  if (!looks_like_path) {
    auto candidate = asset_dir / "scenes" / (spec + ".json");
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  std::string known;
  for (const auto& name : scene_names(asset_dir)) known += (known.empty() ? "" : ", ") + name;
  return Error{"no such file, and no scene of that name" +
                   (known.empty() ? std::string() : " (known: " + known + ")"),
               spec};
}

Expected<Scene> load_scene_spec(const std::filesystem::path& asset_dir, const std::string& spec) {
  auto file = resolve_scene(asset_dir, spec);
  if (!file) return file.error();
  return load_scene(*file);
}

PhysicsOverride read_physics_override(JsonReader& r) {
  PhysicsOverride o;
  auto number = [&r](std::string_view key, Range range) -> std::optional<double> {
    if (!r.has(key)) {
      mark_known(r, key);
      return std::nullopt;
    }
    return r.number(key, range);
  };
  o.step_s = number("step_s", {0.0, 0.02, true, false});
  o.gravity_m_s2 = number("gravity_m_s2", Range::closed(0.0, 100.0));
  o.erp = number("erp", Range::closed(0.0, 1.0));
  o.cfm = number("cfm", Range::closed(0.0, 1.0));
  if (r.has("axle")) {
    o.axle = parse_axle_model(r.choice("axle", {"automatic", "hinge", "bushing"}));
  } else {
    mark_known(r, "axle");
  }
  o.axle_stiffness_n_m = number("axle_stiffness_n_m", {0.0, 1e9, true, false});
  o.axle_damping_n_s_m = number("axle_damping_n_s_m", Range::closed(0.0, 1e6));
  o.axle_tilt_stiffness_nm_rad = number("axle_tilt_stiffness_nm_rad", {0.0, 1e9, true, false});
  o.axle_tilt_damping_nm_s_rad = number("axle_tilt_damping_nm_s_rad", Range::closed(0.0, 1e6));
  return o;
}

PhysicsParams PhysicsOverride::applied_to(PhysicsParams base) const {
  base.step_s = step_s.value_or(base.step_s);
  base.gravity_m_s2 = gravity_m_s2.value_or(base.gravity_m_s2);
  base.erp = erp.value_or(base.erp);
  base.cfm = cfm.value_or(base.cfm);
  base.axle = axle.value_or(base.axle);
  base.axle_stiffness_n_m = axle_stiffness_n_m.value_or(base.axle_stiffness_n_m);
  base.axle_damping_n_s_m = axle_damping_n_s_m.value_or(base.axle_damping_n_s_m);
  base.axle_tilt_stiffness_nm_rad =
      axle_tilt_stiffness_nm_rad.value_or(base.axle_tilt_stiffness_nm_rad);
  base.axle_tilt_damping_nm_s_rad =
      axle_tilt_damping_nm_s_rad.value_or(base.axle_tilt_damping_nm_s_rad);
  return base;
}

}  // namespace wheg::engine
