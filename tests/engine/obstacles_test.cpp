#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

struct Course {
  const char* scene;
  double min_advance_m;  // chassis progress along x
  double min_rise_m;     // highest chassis z above its start: the robot got onto something
};

class Courses : public ::testing::TestWithParam<Course> {};

TEST_P(Courses, AreBuiltAndDrivenOver) {
  const Course& c = GetParam();
  DriveSpec spec;
  spec.command = {0.25, 0.0, 0.105, WheelMode::legged};
  spec.duration_s = 5.0;
  const auto r = drive(scene(c.scene), spec);
  ASSERT_TRUE(r.status.ok()) << c.scene << ": " << r.status.error().describe();
  ASSERT_FALSE(r.poses.empty());
  const double z0 = r.poses.front().pose.p_world_body_m[2];
  std::printf("%-10s advance %.3f m, rise %.3f m, speed %.3f m/s, height %.4f m\n", c.scene,
              r.final_pose.p_world_body_m[0], r.z_max_m - z0, r.stats.speed_mean_m_s,
              r.stats.height_mean_m);
  EXPECT_GT(r.final_pose.p_world_body_m[0], c.min_advance_m);
  EXPECT_GT(r.z_max_m - z0, c.min_rise_m);
}

INSTANTIATE_TEST_SUITE_P(
    Engine, Courses,
    ::testing::Values(Course{"flat", 0.6, -1.0}, Course{"uniform-1", 0.5, -1.0},
                      Course{"uniform-2", 0.5, -1.0}, Course{"uniform-3", 0.4, -1.0},
                      Course{"wavy-1", 0.5, -1.0}, Course{"wavy-2", 0.5, -1.0},
                      Course{"wavy-3", 0.4, -1.0}, Course{"step-15cm", 0.3, 0.03},
                      Course{"pipe-10cm", 0.5, 0.03}, Course{"rocks", 0.4, 0.01},
                      Course{"pipe-rocks", 0.4, 0.03}),
    [](const auto& p) {
      std::string name = p.param.scene;
      for (char& ch : name) ch = ch == '-' ? '_' : ch;
      return name;
    });

TEST(Courses, AMeshFromAFileIsDrivenOver) {
  auto sc = parse_scene(R"({"name": "ramp", "start": {"height_m": 0.1},
      "obstacles": [{"type": "mesh", "file": "../meshes/ramp.obj", "position_m": [0.35, 0]}]})",
                        kAssets / "scenes");
  ASSERT_TRUE(sc.ok()) << sc.error().describe();
  DriveSpec spec;
  spec.command = {0.25, 0.0, 0.1, WheelMode::legged};
  spec.duration_s = 5.0;
  const auto r = drive(*sc, spec);
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  const double z0 = r.poses.front().pose.p_world_body_m[2];
  EXPECT_GT(r.z_max_m - z0, 0.03);  // up the 6 cm bump
  EXPECT_GT(r.final_pose.p_world_body_m[0], 0.6);
}

}  // namespace
}  // namespace wheg::engine::test
