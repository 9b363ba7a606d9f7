#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <wheg/core/vec3.hpp>
#include <wheg/engine/obstacles.hpp>

namespace wheg::engine {
namespace {

const std::filesystem::path kAssets(WHEG_ASSET_DIR);

// Every vertex lies on or behind every face plane, and faces point away from the centroid.
void expect_convex(const Shape& s) {
  ASSERT_EQ(s.kind, ShapeKind::mesh);
  ASSERT_FALSE(s.triangles.empty());
  ASSERT_EQ(s.triangles.size() % 3, 0U);
  auto v = [&s](std::uint32_t i) {
    return Vec3{s.vertices_m[3 * i], s.vertices_m[3 * i + 1], s.vertices_m[3 * i + 2]};
  };
  const std::size_t n = s.vertices_m.size() / 3;
  for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
    const Vec3 a = v(s.triangles[t]);
    const Vec3 normal =
        math::cross(math::sub(v(s.triangles[t + 1]), a), math::sub(v(s.triangles[t + 2]), a));
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LE(math::dot(normal, math::sub(v(static_cast<std::uint32_t>(i)), a)), 1e-12);
    }
  }
}

TEST(ConvexHull, OfACubeHasTwelveOutwardTriangles) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) {
    pts.push_back({(i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0});
  }
  pts.push_back({0.1, 0.2, -0.3});  // inside: not a vertex
  // Perturb so that no four points are coplanar (the hull is for random rocks, whose
  // points are in general position).
  for (std::size_t i = 0; i < 8; ++i) {
    const auto k = static_cast<double>(i);
    pts[i][0] += 1e-3 * std::sin(3.1 * k + 1.0);
    pts[i][1] += 1e-3 * std::sin(5.3 * k + 2.0);
    pts[i][2] += 1e-3 * std::sin(7.7 * k + 3.0);
  }
  const Shape hull = convex_hull(pts);
  EXPECT_EQ(hull.triangles.size(), 36U);
  EXPECT_EQ(hull.vertices_m.size(), 24U);
  expect_convex(hull);
}

TEST(Rocks, AreSeededConvexAndRestOnTheGround) {
  ObstacleSpec spec;
  spec.kind = ObstacleKind::rocks;
  spec.count = 12;
  spec.seed = 5;
  StaticGeometry flat;
  flat.ground_plane = true;
  const auto a = make_rocks(spec, flat);
  const auto b = make_rocks(spec, flat);
  spec.seed = 6;
  const auto c = make_rocks(spec, flat);
  ASSERT_EQ(a.size(), 12U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].vertices_m, b[i].vertices_m);
    EXPECT_EQ(a[i].pose, b[i].pose);
    expect_convex(a[i]);
    double lo = 1e9;
    double hi = -1e9;
    for (std::size_t k = 2; k < a[i].vertices_m.size(); k += 3) {
      lo = std::min(lo, a[i].vertices_m[k] + a[i].pose.p_m[2]);
      hi = std::max(hi, a[i].vertices_m[k] + a[i].pose.p_m[2]);
    }
    EXPECT_NEAR(lo, -spec.embed * (hi - lo), 1e-12);  // 30 % buried
    EXPECT_GE(a[i].pose.p_m[0], spec.area_min_m[0]);
    EXPECT_LE(a[i].pose.p_m[1], spec.area_max_m[1]);
  }
  EXPECT_NE(a[0].vertices_m, c[0].vertices_m);
}

TEST(Mesh, ObjLoadsThroughAssimp) {
  auto mesh = load_mesh(kAssets / "meshes" / "ramp.obj", 1.0);
  ASSERT_TRUE(mesh.ok()) << mesh.error().describe();
  EXPECT_EQ(mesh->triangles.size(), 3U * 12U);  // six quads
  double z_max = 0.0;
  double x_max = 0.0;
  for (std::size_t k = 0; k < mesh->vertices_m.size(); k += 3) {
    x_max = std::max(x_max, mesh->vertices_m[k]);
    z_max = std::max(z_max, mesh->vertices_m[k + 2]);
  }
  EXPECT_NEAR(x_max, 1.6, 1e-6);  // assimp reads single precision
  EXPECT_NEAR(z_max, 0.06, 1e-6);
  auto scaled = load_mesh(kAssets / "meshes" / "ramp.obj", 2.0);
  ASSERT_TRUE(scaled.ok());
  double x2 = 0.0;
  for (std::size_t k = 0; k < scaled->vertices_m.size(); k += 3) {
    x2 = std::max(x2, scaled->vertices_m[k]);
  }
  EXPECT_NEAR(x2, 3.2, 1e-6);
}

TEST(Mesh, StlAndPlyLoadToo) {
  const auto dir = std::filesystem::temp_directory_path() / "wheg_mesh_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tri.stl") << "solid t\n facet normal 0 0 1\n  outer loop\n"
                                    "   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
                                    "  endloop\n endfacet\nendsolid t\n";
  std::ofstream(dir / "tri.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                    "property float y\nproperty float z\nelement face 1\n"
                                    "property list uchar int vertex_indices\nend_header\n"
                                    "0 0 0\n2 0 0\n0 2 0\n3 0 1 2\n";
  for (const char* name : {"tri.stl", "tri.ply"}) {
    auto mesh = load_mesh(dir / name, 1.0);
    ASSERT_TRUE(mesh.ok()) << name << ": " << mesh.error().describe();
    EXPECT_EQ(mesh->triangles.size(), 3U) << name;
  }
  auto missing = load_mesh(dir / "none.obj", 1.0);
  EXPECT_FALSE(missing.ok());
  std::filesystem::remove_all(dir);
}

TEST(Heightfield, HeightAtFollowsTheCellTriangles) {
  HeightfieldGrid g;
  g.nx = 2;
  g.ny = 2;
  g.dx_m = 1.0;
  g.dy_m = 1.0;
  g.z_m = {0.0, 1.0, 2.0, 4.0};  // (0,0) (1,0) (0,1) (1,1)
  EXPECT_DOUBLE_EQ(g.height_at(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(g.height_at(1.0, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(g.height_at(0.5, 0.5), 2.0);  // on the diagonal
  EXPECT_DOUBLE_EQ(g.height_at(1.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(g.height_at(0.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(g.height_at(-5.0, -5.0), 0.0);  // clamped outside
}

}  // namespace
}  // namespace wheg::engine
