#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/obstacles.hpp>
#include <wheg/engine/terrain.hpp>

namespace wheg::engine {
namespace {

// Uniform in [lo, hi) from raw 64-bit draws, identical on every standard library.
double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

Vec3 rotate_y_up_to_z_up(const Vec3& v) {
  return {v[0], -v[2], v[1]};
}

}  // namespace

Expected<Shape> load_mesh(const std::filesystem::path& file, double scale) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_PreTransformVertices |
                                           aiProcess_FindDegenerates | aiProcess_SortByPType);
  if (scene == nullptr) {
    return Error{std::string("cannot read mesh: ") + importer.GetErrorString(), file.string()};
  }
  Shape shape;
  shape.kind = ShapeKind::mesh;
  shape.label = file.filename().string();
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const auto base = static_cast<std::uint32_t>(shape.vertices_m.size() / 3);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      shape.vertices_m.push_back(scale * p.x);
      shape.vertices_m.push_back(scale * p.y);
      shape.vertices_m.push_back(scale * p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines of a mixed file
      for (unsigned k = 0; k < 3; ++k) shape.triangles.push_back(base + face.mIndices[k]);
    }
  }
  if (shape.triangles.empty()) return Error{"mesh has no triangles", file.string()};
  for (double x : shape.vertices_m) {
    if (!std::isfinite(x)) return Error{"mesh has a non-finite vertex", file.string()};
  }
  return shape;
}

Shape convex_hull(const std::vector<Vec3>& points) {
  // Brute force over all triples: fine for the few dozen points of a rock, and exact.
  const std::size_t n = points.size();
  double extent = 0.0;
  for (const auto& p : points) extent = std::max(extent, math::norm(math::sub(p, points[0])));
  const double eps = 1e-9 * std::max(extent, 1e-6);
  std::vector<std::array<std::size_t, 3>> faces;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        const Vec3 normal =
            math::cross(math::sub(points[j], points[i]), math::sub(points[k], points[i]));
        const double len = math::norm(normal);
        if (len < eps * extent) continue;
        int above = 0;
        int below = 0;
        for (std::size_t m = 0; m < n; ++m) {
          if (m == i || m == j || m == k) continue;
          const double d = math::dot(normal, math::sub(points[m], points[i])) / len;
          if (d > eps) ++above;
          if (d < -eps) ++below;
        }
        if (above > 0 && below > 0) continue;
        if (above > 0) {
          faces.push_back({i, k, j});  // flip so that the rest lies behind the face
        } else {
          faces.push_back({i, j, k});
        }
      }
    }
  }
  Shape shape;
  shape.kind = ShapeKind::mesh;
  std::vector<std::int64_t> index(n, -1);
  for (const auto& f : faces) {
    for (std::size_t v : f) {
      if (index[v] < 0) {
        index[v] = static_cast<std::int64_t>(shape.vertices_m.size() / 3);
        shape.vertices_m.insert(shape.vertices_m.end(), points[v].begin(), points[v].end());
      }
      shape.triangles.push_back(static_cast<std::uint32_t>(index[v]));
    }
  }
  return shape;
}

std::vector<Shape> make_rocks(const ObstacleSpec& spec, const StaticGeometry& ground) {
  std::mt19937_64 rng(spec.seed);
  std::vector<Shape> rocks;
  constexpr int kPoints = 16;
  for (int r = 0; r < spec.count; ++r) {
    const double diameter = uniform(rng, spec.rock_size_m[0], spec.rock_size_m[1]);
    const Vec3 axes{0.5 * diameter, 0.5 * diameter * uniform(rng, 0.55, 1.0),
                    0.5 * diameter * uniform(rng, 0.35, 0.8)};
    std::vector<Vec3> cloud;
    for (int i = 0; i < kPoints; ++i) {
      // A random direction (by rejection, portable) on a jittered ellipsoid.
      Vec3 d{0.0, 0.0, 0.0};
      double len = 0.0;
      do {
        d = {uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)};
        len = math::norm(d);
      } while (len < 0.1 || len > 1.0);
      const double jitter = uniform(rng, 0.8, 1.0);
      cloud.push_back({axes[0] * jitter * d[0] / len, axes[1] * jitter * d[1] / len,
                       axes[2] * jitter * d[2] / len});
    }
    const double yaw = uniform(rng, 0.0, 2.0 * std::numbers::pi);
    const Quat q = math::quat_mul(math::quat_yaw(yaw),
                                  math::quat_axis_angle({1.0, 0.0, 0.0}, uniform(rng, -0.4, 0.4)));
    for (auto& p : cloud) p = math::rotate(q, p);
    const double x = uniform(rng, spec.area_min_m[0], spec.area_max_m[0]);
    const double y = uniform(rng, spec.area_min_m[1], spec.area_max_m[1]);
    Shape rock = convex_hull(cloud);
    double z_lo = 1e9;
    double z_hi = -1e9;
    for (std::size_t v = 2; v < rock.vertices_m.size(); v += 3) {
      z_lo = std::min(z_lo, rock.vertices_m[v]);
      z_hi = std::max(z_hi, rock.vertices_m[v]);
    }
    const double base = ground.ground_height_at(x, y);
    rock.pose.p_m = {x, y, base - z_lo - spec.embed * (z_hi - z_lo)};
    rock.friction = spec.friction;
    rock.label = spec.label + " " + std::to_string(r);
    rocks.push_back(std::move(rock));
  }
  return rocks;
}

Expected<StaticGeometry> build_static_geometry(const Scene& scene) {
  StaticGeometry g;
  g.ground_friction = scene.terrain.friction;
  if (scene.terrain.kind == TerrainKind::flat) {
    g.ground_plane = true;
  } else if (scene.terrain.kind == TerrainKind::webots_uneven) {
    g.heightfield = make_webots_uneven_heightfield(scene.terrain);
  } else {
    g.heightfield = make_fbm_heightfield(scene.terrain);
  }
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const ObstacleSpec& o = scene.obstacles[i];
    const std::string where = "obstacles[" + std::to_string(i) + "]";
    switch (o.kind) {
      case ObstacleKind::box: {
        Shape s;
        s.kind = ShapeKind::box;
        s.size_m = o.size_m;
        s.pose.p_m = {o.position_m[0], o.position_m[1], o.base_z_m + 0.5 * o.size_m[2]};
        s.pose.q = math::quat_yaw(o.yaw_rad);
        s.friction = o.friction;
        s.label = o.label;
        g.shapes.push_back(std::move(s));
        break;
      }
      case ObstacleKind::pipe: {
        // A capsule: the rounded ends lie outside the robot's path, and ODE collides
        // capsules with capsules, which it does not with cylinders.
        Shape s;
        s.kind = ShapeKind::capsule;
        s.radius_m = 0.5 * o.diameter_m;
        s.length_m = o.length_m;
        s.pose.p_m = {o.position_m[0], o.position_m[1], o.base_z_m + 0.5 * o.diameter_m};
        s.pose.q = math::quat_mul(math::quat_yaw(o.yaw_rad),
                                  math::quat_axis_angle({1.0, 0.0, 0.0}, -0.5 * std::numbers::pi));
        s.friction = o.friction;
        s.label = o.label;
        g.shapes.push_back(std::move(s));
        break;
      }
      case ObstacleKind::rocks: {
        for (auto& rock : make_rocks(o, g)) g.shapes.push_back(std::move(rock));
        break;
      }
      case ObstacleKind::mesh: {
        auto mesh = load_mesh(o.file, o.scale);
        if (!mesh) return Error{mesh.error().message, where + ".file (" + mesh.error().field + ")"};
        Shape s = std::move(mesh).value();
        if (o.y_up) {
          for (std::size_t v = 0; v + 2 < s.vertices_m.size(); v += 3) {
            const Vec3 p =
                rotate_y_up_to_z_up({s.vertices_m[v], s.vertices_m[v + 1], s.vertices_m[v + 2]});
            s.vertices_m[v] = p[0];
            s.vertices_m[v + 1] = p[1];
            s.vertices_m[v + 2] = p[2];
          }
        }
        s.pose.p_m = {o.position_m[0], o.position_m[1], o.base_z_m};
        s.pose.q = math::quat_yaw(o.yaw_rad);
        s.friction = o.friction;
        if (!o.label.empty()) s.label = o.label;
        g.shapes.push_back(std::move(s));
        break;
      }
    }
  }
  return g;
}

}  // namespace wheg::engine
