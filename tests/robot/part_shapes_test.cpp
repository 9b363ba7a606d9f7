#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include <wheg/core/rotation.hpp>
#include <wheg/robot/arc_curve.hpp>
#include <wheg/robot/part_shapes.hpp>
#include <wheg/robot/robot_description.hpp>
#include <wheg/robot/scene_document_json.hpp>

namespace wheg {
namespace {

using Vec3 = std::array<double, 3>;

RobotDescription paper_robot() {
  auto robot = default_robot_description();
  EXPECT_TRUE(robot.ok());
  return *robot;
}

// Every arc gets one capsule, tagged with its wheel and arc in the radius.
std::vector<PartShape> tagged_arc(std::size_t wheel, int arc) {
  PartShape s;
  s.kind = PartShapeKind::capsule;
  s.radius_m = static_cast<double>(wheel) + 0.01 * arc;
  return {s};
}

TEST(RobotParts, ChassisThenPerWheelOuterInnerAndArcsInTelemetryOrder) {
  const RobotDescription robot = paper_robot();
  const auto parts = robot_parts(robot, tagged_arc);
  const int n = robot.wheels[0].n_arcs;
  ASSERT_EQ(parts.size(), 1U + kWheelCount * (2U + static_cast<std::size_t>(n)));
  EXPECT_EQ(parts[0].name, "chassis");
  EXPECT_EQ(parts[0].kind, PartKind::chassis);
  EXPECT_EQ(parts[0].wheel, -1);
  ASSERT_EQ(parts[0].shapes.size(), 1U);
  EXPECT_EQ(parts[0].shapes[0].kind, PartShapeKind::box);
  EXPECT_EQ(parts[0].shapes[0].size_m, robot.chassis.size_m);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const std::size_t i = outer_hub_part_index(robot, w);
    const std::string prefix = "wheel" + std::to_string(w);
    EXPECT_EQ(parts[i].name, prefix + ".outer_hub");
    EXPECT_EQ(parts[i].kind, PartKind::outer_hub);
    EXPECT_EQ(parts[i + 1].name, prefix + ".inner_hub");
    EXPECT_EQ(parts[i + 1].kind, PartKind::inner_hub);
    EXPECT_EQ(parts[i].shapes[0].radius_m, robot.wheels[w].four_bar.DA_m);
    EXPECT_EQ(parts[i + 1].shapes[0].radius_m, robot.wheels[w].four_bar.DC_m);
    for (int k = 0; k < n; ++k) {
      const RobotPart& arc = parts[i + 2 + static_cast<std::size_t>(k)];
      EXPECT_EQ(arc.name, prefix + ".arc" + std::to_string(k));
      EXPECT_EQ(arc.kind, PartKind::arc);
      EXPECT_EQ(arc.wheel, static_cast<int>(w));
      EXPECT_EQ(arc.arc, k);
      EXPECT_EQ(arc.shapes, tagged_arc(w, k));
    }
  }
}

TEST(RobotParts, HubsAreThinDiscsAboutTheAxle) {
  const auto parts = robot_parts(paper_robot(), tagged_arc);
  const PartShape& hub = parts[1].shapes.at(0);
  EXPECT_EQ(hub.kind, PartShapeKind::cylinder);
  EXPECT_EQ(hub.length_m, 0.01);
  // The cylinder's local z lies along the chassis' y (the axle).
  const Vec3 axis = math::rotate(hub.q, {0.0, 0.0, 1.0});
  EXPECT_NEAR(std::fabs(axis[1]), 1.0, 1e-15);
  EXPECT_NEAR(axis[0], 0.0, 1e-15);
  EXPECT_NEAR(axis[2], 0.0, 1e-15);
}

TEST(CapsuleChain, OneCapsuleASegmentAtItsMidpointAlongIt) {
  const std::vector<Vec3> points{{0, 0, 0}, {0, 0, 2}, {3, 0, 6}};
  const auto capsules = capsule_chain(points, {1, 1, 1}, 0.05);
  ASSERT_EQ(capsules.size(), 2U);
  EXPECT_EQ(capsules[0].kind, PartShapeKind::capsule);
  EXPECT_EQ(capsules[0].radius_m, 0.05);
  EXPECT_EQ(capsules[0].length_m, 2.0);
  EXPECT_EQ(capsules[0].p_m, (Vec3{-1, -1, 0}));  // the midpoint less the origin
  EXPECT_EQ(capsules[0].q, (std::array<double, 4>{1, 0, 0, 0}));
  EXPECT_EQ(capsules[1].length_m, 5.0);
  EXPECT_EQ(capsules[1].p_m, (Vec3{0.5, -1, 3}));
  const Vec3 z = math::rotate(capsules[1].q, {0, 0, 1});
  EXPECT_NEAR(z[0], 0.6, 1e-15);
  EXPECT_NEAR(z[1], 0.0, 1e-15);
  EXPECT_NEAR(z[2], 0.8, 1e-15);
  EXPECT_TRUE(capsule_chain({{1, 2, 3}}, {0, 0, 0}, 0.1).empty());
}

TEST(ArcCurve, RunsOnTheRimFromAToPInTheArcFrame) {
  const FourBar fb = paper_robot().wheels[0].four_bar;
  auto curve = kin::arc_curve(fb, kin::kArcSegments);
  ASSERT_TRUE(curve.ok());
  ASSERT_EQ(curve->size(), static_cast<std::size_t>(kin::kArcSegments) + 1);
  // A is the frame's origin, P lies on its +x axis at AP.
  EXPECT_NEAR(curve->front().x, 0.0, 1e-15);
  EXPECT_NEAR(curve->front().y, 0.0, 1e-15);
  EXPECT_NEAR(curve->back().x, fb.AP_m, 1e-12);
  EXPECT_NEAR(curve->back().y, 0.0, 1e-12);
  // The points between lie on the rim: DA from the wheel centre D.
  auto joints = kin::arc_fk(fb, kin::HubAngles{0.0, kin::rolling_offset_rad(fb)});
  ASSERT_TRUE(joints.ok());
  const kin::Vec2 d = kin::arc_local(*joints, {0.0, 0.0});
  for (std::size_t i = 0; i + 1 < curve->size(); ++i) {
    EXPECT_NEAR(std::hypot((*curve)[i].x - d.x, (*curve)[i].y - d.y), fb.DA_m, 1e-12) << i;
  }
}

TEST(ArcCurve, ALinkageThatDoesNotAssembleIsAnError) {
  FourBar fb = paper_robot().wheels[0].four_bar;
  fb.CB_m = 1e-4;
  EXPECT_FALSE(kin::arc_curve(fb, kin::kArcSegments).ok());
}

TEST(SceneDocumentJson, PartsAsThePageReadsThem) {
  RobotPart part;
  part.name = "wheel1.arc2";
  part.kind = PartKind::arc;
  part.wheel = 1;
  part.arc = 2;
  PartShape capsule;
  capsule.kind = PartShapeKind::capsule;
  capsule.p_m = {0.5, 0.0, -0.25};
  capsule.radius_m = 0.125;
  capsule.length_m = 2.0;
  PartShape box;
  box.size_m = {1.0, 2.0, 3.0};
  part.shapes = {capsule, box};
  EXPECT_EQ(parts_json({part}).dump(),
            R"([{"arc":2,"kind":"arc","name":"wheel1.arc2","shapes":[)"
            R"({"length_m":2.0,"p":[0.5,0.0,-0.25],"q":[1.0,0.0,0.0,0.0],"radius_m":0.125,)"
            R"("shape":"capsule"},)"
            R"({"p":[0.0,0.0,0.0],"q":[1.0,0.0,0.0,0.0],"shape":"box","size_m":[1.0,2.0,3.0]}],)"
            R"("wheel":1}])");
}

TEST(SceneDocumentJson, TheDocumentFrameDefaultsToFlatGroundWithNoObstacles) {
  SceneDocument scene;
  scene.name = "bench";
  scene.revision = 7;
  scene.fidelity = "hardware";
  const auto doc = nlohmann::json::parse(scene_document_json(scene, {}));
  EXPECT_EQ(doc.dump(),
            R"({"fidelity":"hardware","name":"bench","obstacles":[],"parts":[],"revision":7,)"
            R"("terrain":{"kind":"plane"}})");
  scene.terrain = {{"kind", "heightfield"}};
  scene.obstacles = nlohmann::json::array({{{"id", "step"}}});
  const auto parts = robot_parts(paper_robot(), tagged_arc);
  const auto full = nlohmann::json::parse(scene_document_json(scene, parts));
  EXPECT_EQ(full["terrain"]["kind"], "heightfield");
  EXPECT_EQ(full["obstacles"][0]["id"], "step");
  EXPECT_EQ(full["parts"], parts_json(parts));
}

}  // namespace
}  // namespace wheg
