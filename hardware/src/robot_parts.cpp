#include <cmath>

#include <wheg/core/rotation.hpp>
#include <wheg/hardware/robot_parts.hpp>
#include <wheg/robot/arc_curve.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/scene_document_json.hpp>

namespace wheg::hardware {
namespace {

using Vec3 = std::array<double, 3>;

// A point (x rearward, y up) of the wheel plane as a chassis-frame vector.
Vec3 chassis_dir(kin::Vec2 v) {
  return {-v.x, 0.0, v.y};
}

double arc_angle(const kin::ArcJoints& j) {
  return std::atan2(j.P.y - j.A.y, j.P.x - j.A.x);
}

}  // namespace

Expected<RobotParts> RobotParts::build(const RobotDescription& robot) {
  RobotParts out;
  out.robot_ = robot;
  // Every arc of a wheel has the same capsules in its own frame.
  std::array<std::vector<PartShape>, kWheelCount> capsules;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const FourBar& fb = robot.wheels[w].four_bar;
    auto curve = kin::arc_curve(fb, kin::kArcSegments);
    if (!curve) {
      return Error{curve.error().message, "robot.wheels[" + std::to_string(w) + "].four_bar"};
    }
    std::vector<Vec3> points;  // in the part frame: local (x, y) -> (-x, 0, y)
    for (const kin::Vec2& p : *curve) points.push_back(chassis_dir(p));
    capsules[w] = capsule_chain(points, {0.0, 0.0, 0.0}, fb.tip_radius_m);
  }
  out.parts_ =
      robot_parts(robot, [&capsules](std::size_t wheel, int /*arc*/) { return capsules[wheel]; });
  return out;
}

void RobotParts::poses(const std::array<HubState, kHubCount>& hubs, double height_m,
                       std::vector<PartPose>& out) const {
  out.resize(parts_.size());
  // Level chassis at the origin, wheel centres height_m above the ground (z = 0).
  const double z_chassis = height_m - robot_.wheels[0].p_body_wheel_m[2];
  out[0] = PartPose{{0.0, 0.0, z_chassis}, {1.0, 0.0, 0.0, 0.0}};
  std::size_t index = 1;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& module = robot_.wheels[w];
    const Vec3 d{module.p_body_wheel_m[0], module.p_body_wheel_m[1],
                 module.p_body_wheel_m[2] + z_chassis};
    const kin::HubAngles h{hubs[outer_hub(w)].pos_rad, hubs[inner_hub(w)].pos_rad};
    // About the chassis' +y (the axle): a positive angle rolls the robot forward, the same
    // as a counter-clockwise turn in the four-bar's wheel plane.
    out[index++] = PartPose{d, math::quat_about_y(h.outer_rad)};
    out[index++] = PartPose{d, math::quat_about_y(h.inner_rad)};
    for (int k = 0; k < module.n_arcs; ++k, ++index) {
      auto j = kin::arc_fk(module.four_bar, module.n_arcs, k, h);
      if (!j) continue;  // outside the working range: keep what the caller had
      const Vec3 a = chassis_dir(j->A);
      out[index] = PartPose{{d[0] + a[0], d[1], d[2] + a[2]}, math::quat_about_y(arc_angle(*j))};
    }
  }
}

std::string hardware_scene_json(const RobotParts& parts, const std::string& name,
                                std::uint64_t revision) {
  SceneDocument scene;  // flat ground, no obstacles
  scene.name = name;
  scene.revision = revision;
  scene.fidelity = "hardware";
  return scene_document_json(scene, parts.parts());
}

}  // namespace wheg::hardware
