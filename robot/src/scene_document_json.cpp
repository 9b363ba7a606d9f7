#include <wheg/robot/scene_document_json.hpp>

namespace wheg {

nlohmann::json part_shape_json(const PartShape& s) {
  nlohmann::json j{{"shape", to_string(s.kind)}, {"p", s.p_m}, {"q", s.q}};
  switch (s.kind) {
    case PartShapeKind::box:
      j["size_m"] = s.size_m;
      break;
    case PartShapeKind::cylinder:
    case PartShapeKind::capsule:
      j["radius_m"] = s.radius_m;
      j["length_m"] = s.length_m;
      break;
  }
  return j;
}

nlohmann::json parts_json(const std::vector<RobotPart>& parts) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& part : parts) {
    nlohmann::json shapes = nlohmann::json::array();
    for (const auto& s : part.shapes) shapes.push_back(part_shape_json(s));
    list.push_back({{"name", part.name},
                    {"kind", to_string(part.kind)},
                    {"wheel", part.wheel},
                    {"arc", part.arc},
                    {"shapes", shapes}});
  }
  return list;
}

std::string scene_document_json(const SceneDocument& scene, const std::vector<RobotPart>& parts) {
  return nlohmann::json{{"name", scene.name},           {"revision", scene.revision},
                        {"fidelity", scene.fidelity},   {"terrain", scene.terrain},
                        {"obstacles", scene.obstacles}, {"parts", parts_json(parts)}}
      .dump();
}

}  // namespace wheg
