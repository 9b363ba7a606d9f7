#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>

#include <wheg/engine/obstacles.hpp>
#include <wheg/engine/terrain.hpp>
#include <wheg/engine/world.hpp>

namespace wheg::engine {
namespace {

TEST(Terrain, NoiseIsSeededAndBounded) {
  const GradientNoise a(7);
  const GradientNoise b(7);
  const GradientNoise c(8);
  double differs = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double x = 0.137 * i;
    const double y = 0.071 * i - 3.0;
    EXPECT_EQ(a.at(x, y), b.at(x, y));
    differs += std::fabs(a.at(x, y) - c.at(x, y));
    EXPECT_LE(std::fabs(a.at(x, y)), 1.0);
  }
  EXPECT_GT(differs, 1.0);
  EXPECT_EQ(a.at(3.0, -2.0), 0.0);  // gradient noise vanishes on the lattice
}

TEST(Terrain, FbmGridSpansTheRequestedRelief) {
  TerrainSpec spec;
  spec.kind = TerrainKind::fbm;
  spec.size_m = {4.0, 2.0};
  spec.centre_m = {1.0, 0.5};
  spec.resolution_m = 0.05;
  spec.height_m = 0.04;
  const HeightfieldGrid g = make_fbm_heightfield(spec);
  EXPECT_EQ(g.nx, 81);
  EXPECT_EQ(g.ny, 41);
  EXPECT_DOUBLE_EQ(g.x0_m, -1.0);
  EXPECT_DOUBLE_EQ(g.y1_m(), 1.5);
  EXPECT_DOUBLE_EQ(g.min_z_m(), 0.0);
  EXPECT_DOUBLE_EQ(g.max_z_m(), 0.04);
  EXPECT_EQ(make_fbm_heightfield(spec).z_m, g.z_m);
}

TEST(Terrain, FurrowsCrossTheDirectionOfTravel) {
  TerrainSpec spec;
  spec.kind = TerrainKind::fbm;
  spec.size_m = {6.0, 6.0};
  spec.centre_m = {0.0, 0.0};
  spec.resolution_m = 0.02;
  spec.feature_m = {0.35, 4.0};
  const HeightfieldGrid g = make_fbm_heightfield(spec);
  // The surface changes much faster along x than along y.
  double along_x = 0.0;
  double along_y = 0.0;
  for (int iy = 1; iy < g.ny; iy += 7) {
    for (int ix = 1; ix < g.nx; ix += 7) {
      along_x += std::fabs(g.sample(ix, iy) - g.sample(ix - 1, iy));
      along_y += std::fabs(g.sample(ix, iy) - g.sample(ix, iy - 1));
    }
  }
  EXPECT_GT(along_x, 5.0 * along_y);
}

// ODE's heightfield is y-up; ours is z-up. A vertical ray through ODE's own collider
// must meet the surface exactly where HeightfieldGrid::height_at says.
TEST(Terrain, OdeSeesTheSameSurface) {
  auto robot = default_robot_description();
  ASSERT_TRUE(robot.ok());
  Scene scene;
  scene.name = "probe";
  scene.terrain.kind = TerrainKind::fbm;
  scene.terrain.size_m = {3.0, 2.0};
  scene.terrain.centre_m = {0.5, 0.2};
  scene.terrain.resolution_m = 0.05;
  scene.terrain.height_m = 0.1;
  scene.start.position_m = {0.5, 0.2};
  auto world = World::create(*robot, scene, {});
  ASSERT_TRUE(world.ok()) << world.error().describe();
  const HeightfieldGrid& g = *(*world)->static_geometry().heightfield;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 400; ++i) {
    const double x = g.x0_m + 0.05 + (g.x1_m() - g.x0_m - 0.1) * ((rng() >> 11) * 0x1.0p-53);
    const double y = g.y0_m + 0.05 + (g.y1_m() - g.y0_m - 0.1) * ((rng() >> 11) * 0x1.0p-53);
    EXPECT_NEAR((*world)->probe_ground_m(x, y), g.height_at(x, y), 1e-9) << x << ", " << y;
  }
}

// Expected values below come from an independent Python reimplementation of Webots'
// UnevenTerrain.proto (R2023b) and wbrandom.js, in doubles as JavaScript computes:
//   s = 13; perm = []
//   for n in range(1, 257):
//       s = int(math.fmod(float(1140671485 * s) + 12820163.0, 2.0 ** 24))
//       perm.insert(s % n, n)
//   dirs[k] = (cos(2 pi k / 256), sin(2 pi k / 256))
//   surflet(gx, gy) = f(|x - gx|) f(|y - gy|) ((x - gx, y - gy) . dirs[perm[perm[gx] + gy] - 1])
//   with f(d) = 1 - 6 d^5 + 15 d^4 - 10 d^3, noise = the sum over the cell's four corners,
//   fbm = sum_o 0.5^o noise(2^o x, 2^o y), height = size.z (1 + fbm) / 2 at (i / 50, j / 50).
TEST(Terrain, WebotsLcgRoundsLikeJavaScript) {
  EXPECT_EQ(webots_lcg_next(13), 10490524U);
  // 1140671485 * 10490524 exceeds 2^53: exact integers would give 55023.
  EXPECT_EQ(webots_lcg_next(10490524), 55024U);
  EXPECT_LT(webots_lcg_next(2'147'483'647), 1U << 24);
}

TEST(Terrain, WebotsPermutationAndNoiseMatchTheReference) {
  const WebotsPerlin perlin(13);
  const int first[] = {220, 68, 52, 123, 12, 133, 181, 128, 8, 57};
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(perlin.permutation(i), first[i]) << i;
  EXPECT_EQ(perlin.permutation(255), 230);
  EXPECT_EQ(perlin.permutation(256), 220);  // repeated
  std::array<int, 257> seen{};
  for (std::size_t i = 0; i < 256; ++i) ++seen[static_cast<std::size_t>(perlin.permutation(i))];
  for (int v = 1; v <= 256; ++v) EXPECT_EQ(seen[static_cast<std::size_t>(v)], 1) << v;
  EXPECT_NEAR(perlin.noise(0.3, 0.7, 128), 0.09730564013466426, 1e-14);
  EXPECT_NEAR(perlin.noise(1.25, 0.5, 128), -0.06942167691026775, 1e-14);
  EXPECT_EQ(perlin.noise(2.0, 3.0, 128), 0.0);
  EXPECT_NEAR(perlin.fbm(0.3, 0.7, 7), -0.06117217796081076, 1e-14);
  EXPECT_NEAR(perlin.fbm(0.02, 0.96, 7), 0.008469600802200848, 1e-14);
}

TerrainSpec webots_block_ground() {
  TerrainSpec t;
  t.kind = TerrainKind::webots_uneven;
  t.seed = 13;
  t.octaves = 7;
  t.size_m = {5.0, 5.0};
  t.height_scale_m = 0.5;
  t.grid_points = {50, 50};
  t.translation_m = {1.68, 0.0, -0.21};
  return t;
}

TEST(Terrain, WebotsGridIsLaidOutAsTheElevationGrid) {
  const HeightfieldGrid g = make_webots_uneven_heightfield(webots_block_ground());
  ASSERT_EQ(g.nx, 50);
  ASSERT_EQ(g.ny, 50);
  EXPECT_DOUBLE_EQ(g.x0_m, 1.68 - 2.5);
  EXPECT_DOUBLE_EQ(g.y1_m(), 2.5);
  EXPECT_DOUBLE_EQ(g.dx_m, 5.0 / 49.0);
  // Point (0, 49) holds the noise's (i, j) = (0, 0), a lattice zero: height size.z / 2.
  EXPECT_DOUBLE_EQ(g.sample(0, 49), -0.21 + 0.25);
  EXPECT_NEAR(g.sample(0, 0), -0.21 + 0.23612850146969935, 1e-13);
  EXPECT_NEAR(g.sample(49, 0), -0.21 + 0.26494877147471096, 1e-13);
  EXPECT_NEAR(g.sample(17, 31), -0.21 + 0.19819178104031682, 1e-13);
  EXPECT_EQ(make_webots_uneven_heightfield(webots_block_ground()).z_m, g.z_m);
}

struct HeightRange {
  double lo_m = 1e9;
  double hi_m = -1e9;
};

// Heights on a 1 cm raster over [x0, x1] x [y0, y1].
template <typename Height>
HeightRange raster(Height height, double x0, double x1, double y0, double y1) {
  HeightRange r;
  const int nx = static_cast<int>(std::lround((x1 - x0) / 0.01));
  const int ny = static_cast<int>(std::lround((y1 - y0) / 0.01));
  for (int a = 0; a <= nx; ++a) {
    for (int b = 0; b <= ny; ++b) {
      const double z = height(x0 + (x1 - x0) * a / nx, y0 + (y1 - y0) * b / ny);
      r.lo_m = std::min(r.lo_m, z);
      r.hi_m = std::max(r.hi_m, z);
    }
  }
  return r;
}

// The heights authors-webots.md gives for the block world ("The step"), on the bilinear
// surface and on ODE's triangles (what the wheels meet), each within 0.5 mm.
TEST(Terrain, WebotsBlockGroundIsWhereTheAuthorsDocSays) {
  const HeightfieldGrid g = make_webots_uneven_heightfield(webots_block_ground());
  const auto bilinear = [&](double x, double y) { return bilinear_height_at(g, x, y); };
  const auto ode = [&](double x, double y) { return g.height_at(x, y); };
  constexpr double kMm = 0.001;
  const auto check = [&](const std::function<double(double, double)>& height) {
    EXPECT_NEAR(height(0.5, 0.24), -11.3 * kMm, 0.5 * kMm);  // the face, left wheels
    EXPECT_NEAR(height(0.5, -0.24), -3.5 * kMm, 0.5 * kMm);  // right wheels
    const HeightRange approach = raster(height, -0.3, 0.5, -0.3, 0.3);
    EXPECT_NEAR(approach.lo_m, -16.8 * kMm, 0.5 * kMm);
    EXPECT_NEAR(approach.hi_m, 2.4 * kMm, 0.5 * kMm);
    const HeightRange behind = raster(height, 1.2, 1.5, -0.3, 0.3);
    EXPECT_NEAR(behind.lo_m, 27.0 * kMm, 0.5 * kMm);
    EXPECT_NEAR(behind.hi_m, 49.0 * kMm, 0.5 * kMm);
  };
  {
    SCOPED_TRACE("bilinear");
    check(bilinear);
  }
  {
    SCOPED_TRACE("ode");
    check(ode);
  }
  // The reference's bilinear heights to the micrometre.
  EXPECT_NEAR(bilinear(0.5, 0.24), -11.295e-3, 1e-6);
  EXPECT_NEAR(bilinear(0.5, -0.24), -3.541e-3, 1e-6);
}

TEST(Terrain, ObstaclesAreWhereTheSceneSays) {
  auto robot = default_robot_description();
  ASSERT_TRUE(robot.ok());
  Scene scene;
  scene.name = "boxes";
  ObstacleSpec step;
  step.kind = ObstacleKind::box;
  step.position_m = {2.0, 0.0};
  step.size_m = {1.0, 2.0, 0.15};
  ObstacleSpec pipe;
  pipe.kind = ObstacleKind::pipe;
  pipe.position_m = {1.0, 0.0};
  pipe.diameter_m = 0.1;
  scene.obstacles = {step, pipe};
  auto world = World::create(*robot, scene, {});
  ASSERT_TRUE(world.ok());
  EXPECT_NEAR((*world)->probe_ground_m(2.0, 0.3), 0.15, 1e-9);
  EXPECT_NEAR((*world)->probe_ground_m(1.0, 0.9), 0.10, 1e-9);
  EXPECT_NEAR((*world)->probe_ground_m(1.03, 0.0), 0.05 + std::sqrt(0.05 * 0.05 - 0.03 * 0.03),
              1e-9);
  EXPECT_NEAR((*world)->probe_ground_m(0.5, 0.0), 0.0, 1e-12);
}

}  // namespace
}  // namespace wheg::engine
