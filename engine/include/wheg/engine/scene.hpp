#pragma once
// A scene: the ground, the obstacles, the contact and solver settings and where the robot
// starts. Immutable once read; every field, unit and default is in docs/scenes.md.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/geometry.hpp>

namespace wheg::engine {

// How the outer hub is held on the chassis in the articulated model.
//   hinge:   a rigid hinge (exact; one 164-row constraint system for the whole robot).
//   bushing: a stiff spring-damper bearing applied explicitly, so that every wheel is its
//            own ODE island (four 36-row systems; about 5x faster). Stable while the chassis
//            modes stay below omega h ~ 1.5; World::create refuses stiffer settings.
//   automatic (the default): the bushing when its settings are stable for this robot and
//            step, else the hinge; World::axle() says which was taken.
enum class AxleModel { automatic, hinge, bushing };

constexpr std::string_view to_string(AxleModel axle) {
  switch (axle) {
    case AxleModel::hinge:
      return "hinge";
    case AxleModel::bushing:
      return "bushing";
    case AxleModel::automatic:
      break;
  }
  return "automatic";
}

constexpr std::optional<AxleModel> parse_axle_model(std::string_view text) {
  if (text == "automatic") return AxleModel::automatic;
  if (text == "hinge") return AxleModel::hinge;
  if (text == "bushing") return AxleModel::bushing;
  return std::nullopt;
}

struct PhysicsParams {
  double step_s = 0.001;       // fixed physics step
  double gravity_m_s2 = 9.81;  // along -z
  double erp = 0.8;            // joint error reduction (0.8 cut the loop error 4x, facts 7)
  double cfm = 1e-9;           // world constraint force mixing (1e-10..1e-5 keeps loops stiff)
  AxleModel axle = AxleModel::automatic;
  double axle_stiffness_n_m = 2e5;  // bushing: radial and axial
  double axle_damping_n_s_m = 100.0;
  double axle_tilt_stiffness_nm_rad = 400.0;  // bushing: about the two axes across the axle
  double axle_tilt_damping_nm_s_rad = 0.2;
  bool operator==(const PhysicsParams&) const = default;
};

struct ContactParams {
  double friction = 0.65;           // Coulomb mu, arc on floor (the authors' Webots model)
  double soft_erp = 0.2;            // contact penetration correction per step
  double soft_cfm = 1e-5;           // contact softness
  int max_contacts_per_pair = 4;    // asked of the collider for one shape pair
  double dedup_distance_m = 0.003;  // drop a contact this close to one kept on the same body
  double surface_layer_m = 0.0005;  // allowed penetration (no jitter at rest)
  bool operator==(const ContactParams&) const = default;
};

enum class TerrainKind { flat, fbm, webots_uneven };

// flat: the z = 0 plane. fbm: a seeded fractional-Brownian heightfield over a rectangle;
// uniform when feature_m is the same along x and y, furrowed ("wavy") when the feature along
// x is short and along y long, so that the ridges cross the direction of travel.
// webots_uneven: Webots' UnevenTerrain (R2023b) with the same fields, so that a Webots world's
// ground is rebuilt sample for sample (terrain.hpp); its rectangle is size_m centred on
// translation_m, and seed and octaves are randomSeed and perlinNOctaves.
struct TerrainSpec {
  TerrainKind kind = TerrainKind::flat;
  std::uint64_t seed = 1;
  std::array<double, 2> size_m{10.0, 4.0};    // extent along x, y
  std::array<double, 2> centre_m{4.0, 0.0};   // centre of the rectangle
  double resolution_m = 0.02;                 // grid spacing
  double height_m = 0.04;                     // peak-to-valley relief
  std::array<double, 2> feature_m{0.4, 0.4};  // wavelength of the first octave along x, y
  int octaves = 3;
  double friction = -1.0;  // < 0: the contact default
  // webots_uneven only: xDimension, yDimension; size.z; translation of the grid's centre.
  std::array<int, 2> grid_points{50, 50};
  double height_scale_m = 5.0;
  Vec3 translation_m{0.0, 0.0, 0.0};
  bool operator==(const TerrainSpec&) const = default;
};

enum class ObstacleKind { box, pipe, rocks, mesh };
std::string_view to_string(ObstacleKind kind);

struct ObstacleSpec {
  ObstacleKind kind = ObstacleKind::box;
  std::string label;
  std::array<double, 2> position_m{0.0, 0.0};   // box, pipe: footprint centre; mesh: origin x, y
  double base_z_m = 0.0;                        // box, pipe: bottom; mesh: origin z
  double yaw_rad = 0.0;                         // about z; a pipe at 0 lies along y
  Vec3 size_m{1.0, 1.0, 0.1};                   // box
  double diameter_m = 0.1;                      // pipe
  double length_m = 2.0;                        // pipe
  std::uint64_t seed = 1;                       // rocks
  int count = 20;                               // rocks
  std::array<double, 2> area_min_m{0.5, -0.5};  // rocks: scatter rectangle
  std::array<double, 2> area_max_m{3.0, 0.5};
  std::array<double, 2> rock_size_m{0.04, 0.10};  // rocks: diameter range
  double embed = 0.3;                             // rocks: fraction of the height below ground
  std::filesystem::path file;                     // mesh: resolved against the scene's folder
  double scale = 1.0;                             // mesh
  bool y_up = false;                              // mesh: the file is y-up (glTF); turn it z-up
  double friction = -1.0;                         // < 0: the contact default
  bool operator==(const ObstacleSpec&) const = default;
};

struct RobotStart {
  std::array<double, 2> position_m{0.0, 0.0};  // chassis x, y
  double yaw_rad = 0.0;
  // Hub offset at start: the legged offset for this wheel-centre height (tip straight
  // below); absent: arcs collapsed (rolling).
  std::optional<double> height_m;
  std::array<double, 4> outer_hub_rad{0.0, 0.0, 0.0, 0.0};  // phi_O of each wheel at start
  bool operator==(const RobotStart&) const = default;
};

struct Scene {
  std::string name;
  std::string summary;
  std::optional<Fidelity> fidelity;  // preferred fidelity; the caller may override
  PhysicsParams physics{};
  ContactParams contact{};
  TerrainSpec terrain{};
  std::vector<ObstacleSpec> obstacles;
  RobotStart start{};
  std::filesystem::path source;  // the file it was read from (empty when parsed from text)
  bool operator==(const Scene&) const = default;
};

// Parses and validates; errors name the JSON path and the allowed range. Relative mesh
// files are resolved against `base_dir`.
Expected<Scene> parse_scene(std::string_view json_text, const std::filesystem::path& base_dir);
Expected<Scene> load_scene(const std::filesystem::path& file);

// `spec` is an existing file or the name of a scene in <asset_dir>/scenes/ ("uniform-2").
Expected<std::filesystem::path> resolve_scene(const std::filesystem::path& asset_dir,
                                              const std::string& spec);
Expected<Scene> load_scene_spec(const std::filesystem::path& asset_dir, const std::string& spec);

// Names of the scenes shipped in <asset_dir>/scenes/, sorted.
std::vector<std::string> scene_names(const std::filesystem::path& asset_dir);

}  // namespace wheg::engine
