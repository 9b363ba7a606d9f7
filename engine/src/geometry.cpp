#include <algorithm>
#include <cmath>

#include <wheg/engine/geometry.hpp>

namespace wheg::engine {

std::string_view to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::plane:
      return "plane";
    case ShapeKind::box:
      return "box";
    case ShapeKind::sphere:
      return "sphere";
    case ShapeKind::capsule:
      return "capsule";
    case ShapeKind::cylinder:
      return "cylinder";
    case ShapeKind::mesh:
      return "mesh";
  }
  return "unknown";
}

double HeightfieldGrid::height_at(double x_m, double y_m) const {
  if (nx < 2 || ny < 2) return z_m.empty() ? 0.0 : z_m.front();
  const double fx = std::clamp((x_m - x0_m) / dx_m, 0.0, static_cast<double>(nx - 1));
  const double fy = std::clamp((y_m - y0_m) / dy_m, 0.0, static_cast<double>(ny - 1));
  const int ix = std::min(static_cast<int>(fx), nx - 2);
  const int iy = std::min(static_cast<int>(fy), ny - 2);
  const double u = fx - ix;
  const double v = fy - iy;
  const double z00 = sample(ix, iy);
  const double z10 = sample(ix + 1, iy);
  const double z01 = sample(ix, iy + 1);
  const double z11 = sample(ix + 1, iy + 1);
  // ODE splits each cell along the diagonal (ix, iy) - (ix + 1, iy + 1) in this frame
  // (checked against ray casts in tests/engine/terrain_test.cpp).
  if (u >= v) return z00 + u * (z10 - z00) + v * (z11 - z10);
  return z00 + v * (z01 - z00) + u * (z11 - z01);
}

double HeightfieldGrid::min_z_m() const {
  return z_m.empty() ? 0.0 : *std::min_element(z_m.begin(), z_m.end());
}

double HeightfieldGrid::max_z_m() const {
  return z_m.empty() ? 0.0 : *std::max_element(z_m.begin(), z_m.end());
}

double StaticGeometry::ground_height_at(double x_m, double y_m) const {
  if (heightfield) return heightfield->height_at(x_m, y_m);
  return 0.0;
}

}  // namespace wheg::engine
