#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include <wheg/robot/robot_description.hpp>

namespace wheg {
namespace {

const std::filesystem::path kRobots = std::filesystem::path(WHEG_ASSET_DIR) / "robots";

nlohmann::json paper_json() {
  return nlohmann::json::parse(std::string(default_robot_json()));
}

TEST(RobotDescription, PaperRobotMatchesTableV) {
  auto robot = load_robot_description(kRobots / "wheg5-paper.json");
  ASSERT_TRUE(robot.ok()) << robot.error().describe();
  EXPECT_EQ(robot->name, "wheg5-paper");
  for (const auto& w : robot->wheels) {
    EXPECT_EQ(w.n_arcs, 5);
    EXPECT_DOUBLE_EQ(w.four_bar.AB_m, 0.015);
    EXPECT_DOUBLE_EQ(w.four_bar.DA_m, 0.065);
    EXPECT_DOUBLE_EQ(w.four_bar.DC_m, 0.028);
    EXPECT_DOUBLE_EQ(w.four_bar.CB_m, 0.0453);
    EXPECT_DOUBLE_EQ(w.four_bar.AP_m, 0.0623);
    EXPECT_NEAR(w.four_bar.alpha_AB_rad, 59.4 * std::numbers::pi / 180.0, 1e-12);
    EXPECT_DOUBLE_EQ(w.outer_axis.belt_ratio, 9.0);
    EXPECT_DOUBLE_EQ(w.inner_axis.belt_ratio, 9.0);
  }
  EXPECT_EQ(robot->planetary.sun_teeth, 24);
  EXPECT_EQ(robot->planetary.planet_teeth, 29);
  EXPECT_EQ(robot->planetary.ring_teeth, 82);
  EXPECT_NEAR(robot->total_mass_kg(), 8.0, 1e-9);
  // Wheel order 0 FL, 1 FR, 2 RL, 3 RR; x forward, y left.
  EXPECT_NEAR(robot->wheels[0].p_body_wheel_m[0], 0.15495, 1e-12);
  EXPECT_NEAR(robot->wheels[0].p_body_wheel_m[1], 0.25655, 1e-12);
  EXPECT_NEAR(robot->wheels[3].p_body_wheel_m[0], -0.15495, 1e-12);
  EXPECT_NEAR(robot->wheels[3].p_body_wheel_m[1], -0.25655, 1e-12);
  // ODrive node ids 0x0A..0x11, two per wheel.
  EXPECT_EQ(robot->wheels[0].outer_axis.node_id, 0x0A);
  EXPECT_EQ(robot->wheels[3].inner_axis.node_id, 0x11);
  EXPECT_EQ(robot->wheels[1].outer_axis.direction, -1);
}

TEST(RobotDescription, DefaultIsTheEmbeddedPaperRobot) {
  auto embedded = default_robot_description();
  auto file = load_robot_description(kRobots / "wheg5-paper.json");
  ASSERT_TRUE(embedded.ok());
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(*embedded, *file);
}

TEST(RobotDescription, RepoRobotHasTheRepositoryWheels) {
  auto robot = load_robot_description(kRobots / "wheg5-repo.json");
  ASSERT_TRUE(robot.ok()) << robot.error().describe();
  EXPECT_DOUBLE_EQ(robot->wheels[0].four_bar.CB_m, 0.049021);
  EXPECT_DOUBLE_EQ(robot->wheels[3].four_bar.CB_m, 0.045521);
  EXPECT_DOUBLE_EQ(robot->wheels[3].four_bar.DC_m, 0.030);
  EXPECT_DOUBLE_EQ(robot->wheels[0].outer_axis.belt_ratio, 9.0);
  EXPECT_NEAR(robot->wheels[1].outer_axis.belt_ratio, 40.0 / 15.0 * 40.0 / 20.0, 1e-12);
}

TEST(RobotDescription, MissingFileNamesThePath) {
  auto robot = load_robot_description("/nonexistent/robot.json");
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.error().field, "/nonexistent/robot.json");
}

struct Malformed {
  const char* label;
  void (*edit)(nlohmann::json&);
  const char* field;
  const char* message_part;
};

const Malformed kMalformed[] = {
    {"negative link", [](nlohmann::json& j) { j["wheels"][2]["four_bar"]["CB_m"] = -0.01; },
     "wheels[2].four_bar.CB_m", "must be > 0"},
    {"zero link", [](nlohmann::json& j) { j["wheels"][2]["four_bar"]["CB_m"] = 0.0; },
     "wheels[2].four_bar.CB_m", "must be > 0"},
    {"string for number", [](nlohmann::json& j) { j["wheels"][0]["four_bar"]["AB_m"] = "15"; },
     "wheels[0].four_bar.AB_m", "must be a number"},
    {"missing field", [](nlohmann::json& j) { j["wheels"][1]["four_bar"].erase("AP_m"); },
     "wheels[1].four_bar.AP_m", "is required"},
    {"three wheels", [](nlohmann::json& j) { j["wheels"].erase(3); }, "wheels",
     "exactly 4 entries"},
    {"too few arcs", [](nlohmann::json& j) { j["wheels"][3]["n_arcs"] = 2; }, "wheels[3].n_arcs",
     "[3, 12]"},
    {"fractional arcs", [](nlohmann::json& j) { j["wheels"][3]["n_arcs"] = 5.5; },
     "wheels[3].n_arcs", "integer"},
    {"gears do not mesh", [](nlohmann::json& j) { j["planetary"]["ring_teeth"] = 80; },
     "planetary.ring_teeth", "sun_teeth + 2 * planet_teeth"},
    {"unknown key", [](nlohmann::json& j) { j["chassis"]["colour"] = "red"; }, "chassis.colour",
     "unknown key"},
    {"direction zero", [](nlohmann::json& j) { j["wheels"][1]["outer_axis"]["direction"] = 0; },
     "wheels[1].outer_axis.direction", "+1 or -1"},
    {"node id too large", [](nlohmann::json& j) { j["wheels"][0]["inner_axis"]["node_id"] = 64; },
     "wheels[0].inner_axis.node_id", "[0, 63]"},
    {"duplicate node id", [](nlohmann::json& j) { j["wheels"][2]["outer_axis"]["node_id"] = 0x0A; },
     "wheels[2].outer_axis.node_id", "unique"},
    {"chassis size wrong length",
     [](nlohmann::json& j) {
       j["chassis"]["size_m"] = {0.3, 0.2};
     },
     "chassis.size_m", "array of 3"},
    {"alpha out of range",
     [](nlohmann::json& j) { j["wheels"][0]["four_bar"]["alpha_AB_deg"] = 190; },
     "wheels[0].four_bar.alpha_AB_deg", "(0, 180)"},
    {"pivot beyond tip", [](nlohmann::json& j) { j["wheels"][0]["four_bar"]["AB_m"] = 0.07; },
     "wheels[0].four_bar.AB_m", "< AP_m"},
    {"linkage that cannot close",
     [](nlohmann::json& j) {
       j["wheels"][1]["four_bar"]["CB_m"] = 0.09;
       j["wheels"][1]["four_bar"]["DC_m"] = 0.01;
     },
     "wheels[1].four_bar.CB_m", "linkage"},
    {"wheels not an array", [](nlohmann::json& j) { j["wheels"] = 4; }, "wheels", "array"},
};

class MalformedRobot : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedRobot, NamesThePathAndTheRange) {
  auto doc = paper_json();
  GetParam().edit(doc);
  auto robot = parse_robot_description(doc.dump());
  ASSERT_FALSE(robot.ok()) << GetParam().label;
  EXPECT_EQ(robot.error().field, GetParam().field) << robot.error().describe();
  EXPECT_NE(robot.error().message.find(GetParam().message_part), std::string::npos)
      << robot.error().describe();
}

std::string case_name(const ::testing::TestParamInfo<Malformed>& info) {
  std::string name;
  for (const char* c = info.param.label; *c != '\0'; ++c) name += std::isalnum(*c) ? *c : '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(All, MalformedRobot, ::testing::ValuesIn(kMalformed), case_name);

TEST(RobotDescription, NotJsonAtAll) {
  auto robot = parse_robot_description("{\"name\": ");
  ASSERT_FALSE(robot.ok());
  EXPECT_NE(robot.error().message.find("not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace wheg
