#pragma once
// Plain-value descriptions of shapes and poses: what a viewer or a recorder needs of the
// world, with no ODE type in sight. World frame: z up, x forward at the robot's start.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wheg::engine {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // unit quaternion w, x, y, z

struct Pose {
  Vec3 p_m{0.0, 0.0, 0.0};
  Quat q{1.0, 0.0, 0.0, 0.0};
  bool operator==(const Pose&) const = default;
};

enum class ShapeKind { plane, box, sphere, capsule, cylinder, mesh };
std::string_view to_string(ShapeKind kind);

// One collision shape of the static geometry, `pose` in the world frame (the robot's parts
// are robot/part_shapes.hpp's). Capsules and cylinders have their axis along local z and
// `length_m` is the straight part (a capsule adds a half-sphere of `radius_m` at each end).
// A plane is the local z = 0 plane with normal +z.
struct Shape {
  ShapeKind kind = ShapeKind::box;
  Pose pose{};
  Vec3 size_m{0.0, 0.0, 0.0};  // box: full extents along local x, y, z
  double radius_m = 0.0;
  double length_m = 0.0;
  std::vector<double> vertices_m;        // mesh: x0 y0 z0 x1 y1 z1 ... in the shape frame
  std::vector<std::uint32_t> triangles;  // mesh: three vertex indices a triangle, CCW outward
  double friction = -1.0;                // < 0: the scene's default
  std::string label;                     // "step", "pipe", "rock 3", a mesh file name ...
};

// Terrain heights on a regular grid, z up. Sample (ix, iy) sits at
// (x0_m + ix dx_m, y0_m + iy dy_m) with height z_m[iy * nx + ix].
struct HeightfieldGrid {
  double x0_m = 0.0;
  double y0_m = 0.0;
  double dx_m = 0.0;
  double dy_m = 0.0;
  int nx = 0;
  int ny = 0;
  std::vector<double> z_m;

  double x1_m() const { return x0_m + (nx - 1) * dx_m; }
  double y1_m() const { return y0_m + (ny - 1) * dy_m; }
  double sample(int ix, int iy) const {
    return z_m[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(ix)];
  }
  bool contains(double x_m, double y_m) const {
    return x_m >= x0_m && x_m <= x1_m() && y_m >= y0_m && y_m <= y1_m();
  }
  // Height under (x, y) on ODE's two-triangles-a-cell surface; clamped to the edge outside.
  double height_at(double x_m, double y_m) const;
  double min_z_m() const;
  double max_z_m() const;
};

// Everything that does not move: the ground (a plane or a heightfield) and the obstacles.
struct StaticGeometry {
  bool ground_plane = false;  // the z = 0 plane
  std::optional<HeightfieldGrid> heightfield;
  double ground_friction = -1.0;  // < 0: the scene's default
  std::vector<Shape> shapes;

  // Ground height under (x, y), ignoring obstacles.
  double ground_height_at(double x_m, double y_m) const;
};

}  // namespace wheg::engine
