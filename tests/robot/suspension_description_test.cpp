// The suspension fields of a robot description (docs/robots.md): ranges, the weight check,
// the static rest, and the authors' Webots robot that uses them.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <wheg/robot/robot_description.hpp>
#include <wheg/robot/robot_json.hpp>

namespace wheg {
namespace {

const std::filesystem::path kRobots = std::filesystem::path(WHEG_ASSET_DIR) / "robots";

nlohmann::json webots_json() {
  std::ifstream in(kRobots / "wheg5-webots.json");
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

TEST(RobotSuspension, WebotsRobotHasTheAuthorsValues) {
  auto robot = load_robot_description(kRobots / "wheg5-webots.json");
  ASSERT_TRUE(robot.ok()) << robot.error().describe();
  EXPECT_DOUBLE_EQ(robot->chassis.mass_kg, 10.0);
  EXPECT_DOUBLE_EQ(robot->track_width_m, 0.48);
  EXPECT_FALSE(robot->planetary.present);
  EXPECT_NEAR(robot->total_mass_kg(), 11.36, 0.01);  // authors-webots.md: about 11.4 kg
  for (const auto& w : robot->wheels) {
    ASSERT_TRUE(w.suspension.has_value());
    EXPECT_DOUBLE_EQ(w.suspension->stroke_m, 0.02);
    EXPECT_DOUBLE_EQ(w.suspension->stiffness_n_m, 1000.0);
    EXPECT_DOUBLE_EQ(w.suspension->damping_n_s_m, 1000.0);
    EXPECT_DOUBLE_EQ(w.drive_box_mass_kg, 0.3);
    EXPECT_DOUBLE_EQ(w.outer_axis.belt_ratio, 1.0);
    EXPECT_DOUBLE_EQ(w.inner_axis.belt_ratio, 1.0);
    EXPECT_DOUBLE_EQ(w.four_bar.CB_m, 0.049021);
    // The beam's underside (0.02 below its centre) is level with the wheel centres.
    EXPECT_DOUBLE_EQ(w.p_body_wheel_m[2], -0.5 * robot->chassis.size_m[2]);
  }
  EXPECT_DOUBLE_EQ(robot->motor.torque_max_nm, 10.0);
  EXPECT_DOUBLE_EQ(robot->motor.speed_max_rad_s, 10.0);
  EXPECT_DOUBLE_EQ(robot->motor.pos_gain_1_s, 10.0);
  const nlohmann::json printed = robot_to_json(*robot);
  EXPECT_EQ(printed["wheels"][0]["suspension"]["rests_on"], "bump_stop");
}

TEST(RobotSuspension, WebotsSlidersRestOnTheirBumpStop) {
  auto robot = load_robot_description(kRobots / "wheg5-webots.json");
  ASSERT_TRUE(robot.ok());
  const double load = suspension_load_n(*robot);
  EXPECT_NEAR(load, 24.525, 1e-9);  // a quarter of the 10 kg body
  const SuspensionRest rest = suspension_rest(*robot->wheels[0].suspension, load);
  EXPECT_EQ(rest.on, SuspensionRest::On::bump_stop);
  EXPECT_DOUBLE_EQ(rest.travel_m, 0.0);
  EXPECT_NEAR(rest.spring_travel_m, 0.01 - 0.024525, 1e-12);
  EXPECT_NEAR(rest.stop_load_n, 24.525 - 10.0, 1e-9);
}

TEST(RobotSuspension, RestOnTheSpringAndOnTheDroopStop) {
  Suspension s{0.02, 0.015, 3000.0, 100.0, true};
  SuspensionRest rest = suspension_rest(s, 24.0);
  EXPECT_EQ(rest.on, SuspensionRest::On::spring);
  EXPECT_NEAR(rest.travel_m, 0.015 - 0.008, 1e-12);
  EXPECT_DOUBLE_EQ(rest.stop_load_n, 0.0);
  s.neutral_m = 0.05;  // preloaded past the stroke
  rest = suspension_rest(s, 24.0);
  EXPECT_EQ(rest.on, SuspensionRest::On::droop_stop);
  EXPECT_DOUBLE_EQ(rest.travel_m, 0.02);
  EXPECT_NEAR(rest.stop_load_n, 3000.0 * 0.03 - 24.0, 1e-9);
}

TEST(RobotSuspension, RobotsWithoutOneAreUnchanged) {
  for (const char* name : {"wheg5-paper.json", "wheg5-repo.json"}) {
    auto robot = load_robot_description(kRobots / name);
    ASSERT_TRUE(robot.ok());
    for (const auto& w : robot->wheels) {
      EXPECT_FALSE(w.suspension.has_value());
      EXPECT_EQ(w.drive_box_mass_kg, 0.0);
    }
    EXPECT_FALSE(robot_to_json(*robot)["wheels"][0].contains("suspension"));
  }
}

TEST(RobotSuspension, PlanetaryAbsentNeedsNoTeeth) {
  nlohmann::json j = webots_json();
  ASSERT_FALSE(j["planetary"].contains("sun_teeth"));
  ASSERT_TRUE(parse_robot_description(j.dump()).ok());
  j["planetary"]["present"] = true;  // a stage needs its teeth
  auto robot = parse_robot_description(j.dump());
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.error().field, "planetary.sun_teeth");
}

struct BadSuspension {
  const char* label;
  void (*edit)(nlohmann::json&);
  const char* field;
  const char* message_part;
};

const BadSuspension kBad[] = {
    {"zero stroke", [](nlohmann::json& j) { j["wheels"][1]["suspension"]["stroke_m"] = 0.0; },
     "wheels[1].suspension.stroke_m", "(0, 0.2]"},
    {"long stroke", [](nlohmann::json& j) { j["wheels"][1]["suspension"]["stroke_m"] = 0.5; },
     "wheels[1].suspension.stroke_m", "(0, 0.2]"},
    {"negative stiffness",
     [](nlohmann::json& j) { j["wheels"][2]["suspension"]["stiffness_n_m"] = -1000.0; },
     "wheels[2].suspension.stiffness_n_m", "(0, 1e+07]"},
    {"zero damping", [](nlohmann::json& j) { j["wheels"][3]["suspension"]["damping_n_s_m"] = 0.0; },
     "wheels[3].suspension.damping_n_s_m", "(0, 1e+06]"},
    {"negative neutral",
     [](nlohmann::json& j) { j["wheels"][0]["suspension"]["neutral_m"] = -0.01; },
     "wheels[0].suspension.neutral_m", "[0, 1]"},
    {"missing stiffness",
     [](nlohmann::json& j) { j["wheels"][0]["suspension"].erase("stiffness_n_m"); },
     "wheels[0].suspension.stiffness_n_m", "is required"},
    {"unknown key", [](nlohmann::json& j) { j["wheels"][0]["suspension"]["preload_n"] = 3.0; },
     "wheels[0].suspension.preload_n", "unknown key"},
    {"stop not a boolean", [](nlohmann::json& j) { j["wheels"][0]["suspension"]["bump_stop"] = 1; },
     "wheels[0].suspension.bump_stop", "true or false"},
    {"negative drive box",
     [](nlohmann::json& j) { j["wheels"][2]["masses"]["drive_box_kg"] = -0.3; },
     "wheels[2].masses.drive_box_kg", "[0, 100]"},
    {"carriage without mass",
     [](nlohmann::json& j) { j["wheels"][2]["masses"]["drive_box_kg"] = 0.0; },
     "wheels[2].masses.drive_box_kg", "must be > 0 with a suspension"},
    {"drive box without a slider", [](nlohmann::json& j) { j["wheels"][3].erase("suspension"); },
     "wheels[3].masses.drive_box_kg", "must be 0 without a suspension"},
    // No bump stop: the spring alone must hold the chassis' quarter (24.5 N) within the
    // stroke: 1000 N/m relaxed 10 mm below the top would need 24.5 mm.
    {"spring too soft without a bump stop",
     [](nlohmann::json& j) { j["wheels"][1]["suspension"]["bump_stop"] = false; },
     "wheels[1].suspension.stiffness_n_m", "cannot hold the robot"},
    {"relaxed at the top without a bump stop",
     [](nlohmann::json& j) {
       j["wheels"][1]["suspension"]["bump_stop"] = false;
       j["wheels"][1]["suspension"]["neutral_m"] = 0.0;
     },
     "wheels[1].suspension.stiffness_n_m", "infinity"},
};

class BadSuspensionTest : public ::testing::TestWithParam<BadSuspension> {};

TEST_P(BadSuspensionTest, NamesThePathAndTheRange) {
  nlohmann::json j = webots_json();
  GetParam().edit(j);
  auto robot = parse_robot_description(j.dump());
  ASSERT_FALSE(robot.ok()) << GetParam().label;
  EXPECT_EQ(robot.error().field, GetParam().field) << robot.error().describe();
  EXPECT_NE(robot.error().message.find(GetParam().message_part), std::string::npos)
      << robot.error().describe();
}

std::string case_name(const ::testing::TestParamInfo<BadSuspension>& info) {
  std::string name;
  for (const char* c = info.param.label; *c != '\0'; ++c) {
    if (std::isalnum(static_cast<unsigned char>(*c))) name += *c;
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(All, BadSuspensionTest, ::testing::ValuesIn(kBad), case_name);

TEST(RobotSuspension, AStiffEnoughSpringHoldsWithoutABumpStop) {
  nlohmann::json j = webots_json();
  for (auto& w : j["wheels"]) {
    w["suspension"]["bump_stop"] = false;
    w["suspension"]["stiffness_n_m"] = 2500.0;  // 24.5 N: 9.8 mm of the 10 mm above neutral
  }
  auto robot = parse_robot_description(j.dump());
  ASSERT_TRUE(robot.ok()) << robot.error().describe();
  const SuspensionRest rest =
      suspension_rest(*robot->wheels[0].suspension, suspension_load_n(*robot));
  EXPECT_EQ(rest.on, SuspensionRest::On::spring);
  EXPECT_NEAR(rest.travel_m, 0.01 - 24.525 / 2500.0, 1e-12);
}

}  // namespace
}  // namespace wheg
