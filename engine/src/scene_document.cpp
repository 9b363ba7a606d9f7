// The scene as a viewer needs it (Session::scene_json): plain JSON of the static geometry;
// the document's frame and the robot's parts are written by robot/scene_document_json.

#include <algorithm>
#include <nlohmann/json.hpp>

#include <wheg/engine/scene_document.hpp>
#include <wheg/robot/scene_document_json.hpp>

namespace wheg::engine {
namespace {

// An obstacle's shape (robot parts have their own writer, part_shape_json).
nlohmann::json shape_json(const Shape& s) {
  nlohmann::json j{{"shape", to_string(s.kind)}, {"p", s.pose.p_m}, {"q", s.pose.q}};
  switch (s.kind) {
    case ShapeKind::box:
      j["size_m"] = s.size_m;
      break;
    case ShapeKind::sphere:
      j["radius_m"] = s.radius_m;
      break;
    case ShapeKind::capsule:
    case ShapeKind::cylinder:
      j["radius_m"] = s.radius_m;
      j["length_m"] = s.length_m;
      break;
    case ShapeKind::mesh:
      j["vertices_m"] = s.vertices_m;
      j["triangles"] = s.triangles;
      break;
    case ShapeKind::plane:
      break;
  }
  if (!s.label.empty()) j["label"] = s.label;
  return j;
}

// A grid thinned by a whole stride so that neither side exceeds max_grid samples.
nlohmann::json heightfield_json(const HeightfieldGrid& grid, std::size_t max_grid) {
  const int stride = std::max(
      1, static_cast<int>((static_cast<std::size_t>(std::max(grid.nx, grid.ny)) + max_grid - 1) /
                          max_grid));
  const int nx = (grid.nx - 1) / stride + 1;
  const int ny = (grid.ny - 1) / stride + 1;
  std::vector<double> z;
  z.reserve(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) z.push_back(grid.sample(ix * stride, iy * stride));
  }
  return {{"kind", "heightfield"},
          {"origin_m", {grid.x0_m, grid.y0_m}},
          {"spacing_m", {grid.dx_m * stride, grid.dy_m * stride}},
          {"samples", {nx, ny}},
          {"heights_m", z}};
}

}  // namespace

std::string scene_document(const World& world, std::uint64_t revision, std::size_t max_grid) {
  const StaticGeometry& geometry = world.static_geometry();
  nlohmann::json terrain = geometry.heightfield ? heightfield_json(*geometry.heightfield, max_grid)
                                                : nlohmann::json{{"kind", "plane"}};
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& shape : geometry.shapes) {
    if (shape.kind == ShapeKind::plane) continue;
    nlohmann::json j = shape_json(shape);
    // Rocks of one scatter are labelled "<id> <n>": the id is what `remove` takes.
    j["id"] = shape.label.substr(0, shape.label.find(' '));
    obstacles.push_back(std::move(j));
  }
  SceneDocument scene;
  scene.name = world.scene().name;
  scene.revision = revision;
  scene.fidelity = to_string(world.fidelity());
  scene.terrain = std::move(terrain);
  scene.obstacles = std::move(obstacles);
  return scene_document_json(scene, world.parts());
}

}  // namespace wheg::engine
