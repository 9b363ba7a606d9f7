#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <wheg/engine/scene.hpp>

namespace wheg::engine {
namespace {

const std::filesystem::path kAssets(WHEG_ASSET_DIR);

TEST(Scene, EveryShippedSceneLoads) {
  const std::vector<std::string> expected = {"flat",
                                             "pipe-10cm",
                                             "pipe-rocks",
                                             "rocks",
                                             "step-15cm",
                                             "uniform-1",
                                             "uniform-2",
                                             "uniform-3",
                                             "wavy-1",
                                             "wavy-2",
                                             "wavy-3",
                                             "webots-obstacles-block",
                                             "webots-uneven-ufrm1"};
  EXPECT_EQ(scene_names(kAssets), expected);
  for (const auto& name : expected) {
    auto s = load_scene_spec(kAssets, name);
    ASSERT_TRUE(s.ok()) << name << ": " << s.error().describe();
    EXPECT_EQ(s->name, name);
    EXPECT_FALSE(s->summary.empty()) << name;
  }
}

TEST(Scene, TerrainKindsAndScales) {
  for (int i = 1; i <= 3; ++i) {
    auto u = load_scene_spec(kAssets, "uniform-" + std::to_string(i));
    auto w = load_scene_spec(kAssets, "wavy-" + std::to_string(i));
    ASSERT_TRUE(u.ok() && w.ok());
    EXPECT_EQ(u->terrain.kind, TerrainKind::fbm);
    EXPECT_DOUBLE_EQ(u->terrain.feature_m[0], u->terrain.feature_m[1]);
    // Furrows: short features along the travel direction x, long across it.
    EXPECT_LT(4.0 * w->terrain.feature_m[0], w->terrain.feature_m[1]);
    EXPECT_NEAR(u->terrain.height_m, 0.02 * i, 1e-12);
    EXPECT_NEAR(w->terrain.height_m, 0.02 * i, 1e-12);
  }
  auto flat = load_scene_spec(kAssets, "flat");
  ASSERT_TRUE(flat.ok());
  EXPECT_EQ(flat->terrain.kind, TerrainKind::flat);
  EXPECT_DOUBLE_EQ(flat->contact.friction, 0.65);  // the authors' Webots arc-floor value
}

// The two Webots worlds of the authors' logged runs (authors-webots.md).
TEST(Scene, WebotsWorldsCarryTheirUnevenTerrainFields) {
  auto turn = load_scene_spec(kAssets, "webots-uneven-ufrm1");
  auto block = load_scene_spec(kAssets, "webots-obstacles-block");
  ASSERT_TRUE(turn.ok() && block.ok());
  const TerrainSpec& t = turn->terrain;
  EXPECT_EQ(t.kind, TerrainKind::webots_uneven);
  EXPECT_EQ(t.seed, 13U);
  EXPECT_EQ(t.octaves, 7);
  EXPECT_EQ(t.grid_points, (std::array<int, 2>{50, 50}));
  EXPECT_EQ(t.size_m, (std::array<double, 2>{5.0, 5.0}));
  EXPECT_DOUBLE_EQ(t.height_scale_m, 0.3);
  EXPECT_EQ(t.translation_m, (Vec3{1.68, 0.0, -0.13}));
  EXPECT_DOUBLE_EQ(t.friction, 0.65);
  EXPECT_DOUBLE_EQ(turn->physics.step_s, 0.004);  // 5 ms creeps: the summary
  EXPECT_DOUBLE_EQ(block->terrain.height_scale_m, 0.5);
  EXPECT_EQ(block->terrain.translation_m, (Vec3{1.68, 0.0, -0.21}));
  ASSERT_EQ(block->obstacles.size(), 1U);
  const ObstacleSpec& box = block->obstacles[0];
  EXPECT_NEAR(box.base_z_m + box.size_m[2], 0.12, 1e-12);            // top of the block
  EXPECT_NEAR(box.position_m[0] - 0.5 * box.size_m[0], 0.5, 1e-12);  // its face
  EXPECT_FALSE(block->start.height_m.has_value());                   // arcs folded
}

TEST(Scene, WebotsUnevenDefaultsAreWebots) {
  auto s = parse_scene(R"({"name": "w", "terrain": {"type": "webots_uneven"}})", kAssets);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_EQ(s->terrain.seed, 1U);
  EXPECT_EQ(s->terrain.octaves, 3);
  EXPECT_EQ(s->terrain.grid_points, (std::array<int, 2>{50, 50}));
  EXPECT_EQ(s->terrain.size_m, (std::array<double, 2>{50.0, 50.0}));
  EXPECT_DOUBLE_EQ(s->terrain.height_scale_m, 5.0);
}

TEST(Scene, WebotsUnevenRangesAreStated) {
  auto s =
      parse_scene(R"({"name": "w", "terrain": {"type": "webots_uneven", "octaves": 12}})", kAssets);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().describe(), "terrain.octaves: must be an integer in [1, 9] (got 12)");
  auto z = parse_scene(
      R"({"name": "w", "terrain": {"type": "webots_uneven", "size_m": [5, 5, 12]}})", kAssets);
  ASSERT_FALSE(z.ok());
  EXPECT_EQ(z.error().describe(),
            "terrain.size_m[2]: the height scale must be in (0, 10] (got 12.0)");
}

TEST(Scene, ResolvesNamesAndPaths) {
  auto by_name = resolve_scene(kAssets, "flat");
  ASSERT_TRUE(by_name.ok());
  auto by_path = resolve_scene(kAssets, by_name->string());
  ASSERT_TRUE(by_path.ok());
  EXPECT_EQ(*by_name, *by_path);
  auto missing = resolve_scene(kAssets, "no-such-scene");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("known: flat"), std::string::npos)
      << missing.error().message;
  EXPECT_EQ(missing.error().field, "no-such-scene");
}

struct BadScene {
  const char* json;
  const char* field;  // expected error path
};

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRefusedWithTheJsonPath) {
  auto s = parse_scene(GetParam().json, kAssets / "scenes");
  ASSERT_FALSE(s.ok()) << GetParam().json;
  EXPECT_EQ(s.error().field, GetParam().field) << s.error().describe();
  EXPECT_FALSE(s.error().message.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Scene, BadSceneTest,
    ::testing::Values(
        BadScene{R"({"name": "x", "physics": {"step_s": 0.5}})", "physics.step_s"},
        BadScene{R"({"name": "x", "physics": {"erp": "high"}})", "physics.erp"},
        BadScene{R"({"name": "x", "physics": {"axle": "magnetic"}})", "physics.axle"},
        BadScene{R"({"name": "x", "contact": {"friction": -1}})", "contact.friction"},
        BadScene{R"({"name": "x", "contact": {"max_contacts_per_pair": 0}})",
                 "contact.max_contacts_per_pair"},
        BadScene{R"({"name": "x", "terrain": {"type": "lava"}})", "terrain.type"},
        BadScene{R"({"name": "x", "terrain": {"type": "fbm", "size_m": [10]}})", "terrain.size_m"},
        BadScene{R"({"name": "x", "terrain": {"type": "fbm", "resolution_m": 0.002,
                    "size_m": [100, 100]}})",
                 "terrain.resolution_m"},
        BadScene{R"({"name": "x", "terrain": {"type": "flat", "seed": 3}})", "terrain.seed"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "seed": 0}})",
                 "terrain.seed"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "x_dimension": 2}})",
                 "terrain.x_dimension"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "y_dimension": 2001}})",
                 "terrain.y_dimension"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "size_m": [5, 5]}})",
                 "terrain.size_m"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "size_m": [5, 0, 1]}})",
                 "terrain.size_m[1]"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven",
                    "translation_m": [1, 0, 2e4]}})",
                 "terrain.translation_m[2]"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "resolution_m": 0.1}})",
                 "terrain.resolution_m"},
        BadScene{R"({"name": "x", "terrain": {"type": "webots_uneven", "size_m": [2, 2, 1]},
                    "start": {"position_m": [0.8, 0]}})",
                 "start"},
        BadScene{R"({"name": "x", "obstacles": [{"type": "box", "position_m": [1, 0],
                    "size_m": [1, 1, -0.1]}]})",
                 "obstacles[0].size_m[2]"},
        BadScene{R"({"name": "x", "obstacles": [{"type": "pipe", "position_m": [1, 0]}]})",
                 "obstacles[0].diameter_m"},
        BadScene{R"({"name": "x", "obstacles": [{"type": "rocks", "area_min_m": [2, 0],
                    "area_max_m": [1, 1]}]})",
                 "obstacles[0].area_max_m"},
        BadScene{R"({"name": "x", "obstacles": [{"type": "mesh", "file": "nope.obj"}]})",
                 "obstacles[0].file"},
        BadScene{R"({"name": "x", "obstacles": [{"type": "cone"}]})", "obstacles[0].type"},
        BadScene{R"({"name": "x", "fidelity": "exact"})", "fidelity"},
        BadScene{R"({"name": "x", "start": {"height_m": -0.1}})", "start.height_m"},
        BadScene{R"({"name": "x", "terrain": {"type": "fbm"}, "start": {"position_m": [20, 0]}})",
                 "start"},
        BadScene{R"({"name": "x", "gravity": 9.81})", "gravity"},
        BadScene{R"({"summary": "no name"})", "name"},
        BadScene{R"({"name": "x", )", "(document)"}));

TEST(Scene, FileErrorsNameTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "wheg_scene_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "bad.json";
  std::ofstream(file) << R"({"name": "bad", "contact": {"soft_erp": 2}})";
  auto s = load_scene(file);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "bad.json: contact.soft_erp");
  std::filesystem::remove_all(dir);
}

TEST(Scene, MeshFilesResolveAgainstTheSceneFolder) {
  auto s = parse_scene(
      R"({"name": "m", "obstacles": [{"type": "mesh", "file": "../meshes/ramp.obj",
          "position_m": [1, 0], "yaw_deg": 90}]})",
      kAssets / "scenes");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  ASSERT_EQ(s->obstacles.size(), 1U);
  EXPECT_TRUE(std::filesystem::is_regular_file(s->obstacles[0].file));
  EXPECT_NEAR(s->obstacles[0].yaw_rad, 1.5707963267948966, 1e-12);
}

}  // namespace
}  // namespace wheg::engine
