#include <gtest/gtest.h>

#include <cmath>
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
