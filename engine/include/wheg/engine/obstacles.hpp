#pragma once
// Static geometry from a scene: ground, boxes, pipes, seeded rocks and meshes loaded with
// assimp (OBJ, STL, PLY, glTF and everything else assimp reads).

#include <cstdint>
#include <filesystem>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/engine/geometry.hpp>
#include <wheg/engine/scene.hpp>

namespace wheg::engine {

// All meshes of the file merged into one triangle mesh, scaled, in the file's frame.
// Error (naming the file) when assimp cannot read it or it holds no triangles.
Expected<Shape> load_mesh(const std::filesystem::path& file, double scale);

// Convex hull of a point cloud as a mesh with outward CCW triangles (points in general
// position; a few dozen points).
Shape convex_hull(const std::vector<Vec3>& points);

// Irregular convex solids scattered over the spec's rectangle, resting on `ground` with
// `embed` of their height below it; the same seed gives the same rocks.
std::vector<Shape> make_rocks(const ObstacleSpec& spec, const StaticGeometry& ground);

// The whole static world of a scene.
Expected<StaticGeometry> build_static_geometry(const Scene& scene);

}  // namespace wheg::engine
