#pragma once
// The scene document of Session::scene_json as JSON text, shared by the simulated and the
// real robot: {"name", "revision", "fidelity", "terrain", "obstacles", "parts"}. The engine
// brings its terrain and obstacles; the hardware a plane and none. The parts are written
// here, one way for every backend (docs/api.md, `get scene`).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/robot/part_shapes.hpp>

namespace wheg {

// {"shape", "p", "q"} and the sizes of its kind: "size_m" (box) or "radius_m" and
// "length_m" (cylinder, capsule).
nlohmann::json part_shape_json(const PartShape& shape);

// [{"name", "kind", "wheel", "arc", "shapes"}, ...] in the order of `parts`.
nlohmann::json parts_json(const std::vector<RobotPart>& parts);

struct SceneDocument {
  std::string name;
  std::uint64_t revision = 0;
  std::string fidelity;  // "articulated", "reduced", "hardware"
  nlohmann::json terrain = nlohmann::json{{"kind", "plane"}};
  nlohmann::json obstacles = nlohmann::json::array();
};

// The whole document, compact.
std::string scene_document_json(const SceneDocument& scene, const std::vector<RobotPart>& parts);

}  // namespace wheg
