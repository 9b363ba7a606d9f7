#include <numbers>

#include <wheg/core/rotation.hpp>
#include <wheg/robot/part_shapes.hpp>

namespace wheg {
namespace {

constexpr double kHubThickness_m = 0.01;

RobotPart hub_part(std::size_t wheel, PartKind kind, double radius_m) {
  RobotPart part;
  part.name =
      "wheel" + std::to_string(wheel) + (kind == PartKind::outer_hub ? ".outer_hub" : ".inner_hub");
  part.kind = kind;
  part.wheel = static_cast<int>(wheel);
  PartShape s;
  s.kind = PartShapeKind::cylinder;
  s.radius_m = radius_m;
  s.length_m = kHubThickness_m;
  s.q = math::quat_axis_angle({1.0, 0.0, 0.0}, -0.5 * std::numbers::pi);  // axis along y
  part.shapes.push_back(s);
  return part;
}

}  // namespace

std::string_view to_string(PartKind kind) {
  switch (kind) {
    case PartKind::chassis:
      return "chassis";
    case PartKind::outer_hub:
      return "outer_hub";
    case PartKind::inner_hub:
      return "inner_hub";
    case PartKind::arc:
      return "arc";
  }
  return "unknown";
}

std::string_view to_string(PartShapeKind kind) {
  switch (kind) {
    case PartShapeKind::box:
      return "box";
    case PartShapeKind::cylinder:
      return "cylinder";
    case PartShapeKind::capsule:
      return "capsule";
  }
  return "unknown";
}

std::vector<PartShape> capsule_chain(const std::vector<std::array<double, 3>>& points_m,
                                     const std::array<double, 3>& origin_m, double radius_m) {
  std::vector<PartShape> out;
  for (std::size_t i = 1; i < points_m.size(); ++i) {
    const math::Vec3& a = points_m[i - 1];
    const math::Vec3& b = points_m[i];
    const math::Vec3 d = math::sub(b, a);
    PartShape s;
    s.kind = PartShapeKind::capsule;
    s.radius_m = radius_m;
    s.length_m = math::norm(d);
    s.p_m = math::sub(math::scale(0.5, math::add(a, b)), origin_m);
    s.q = math::quat_z_to(d);
    out.push_back(s);
  }
  return out;
}

std::vector<RobotPart> robot_parts(const RobotDescription& robot, const ArcShapes& arc_shapes) {
  std::vector<RobotPart> parts;
  RobotPart chassis;
  chassis.name = "chassis";
  chassis.kind = PartKind::chassis;
  PartShape box;
  box.kind = PartShapeKind::box;
  box.size_m = robot.chassis.size_m;
  chassis.shapes.push_back(box);
  parts.push_back(std::move(chassis));
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const WheelModule& module = robot.wheels[w];
    parts.push_back(hub_part(w, PartKind::outer_hub, module.four_bar.DA_m));
    parts.push_back(hub_part(w, PartKind::inner_hub, module.four_bar.DC_m));
    for (int k = 0; k < module.n_arcs; ++k) {
      RobotPart arc;
      arc.name = "wheel" + std::to_string(w) + ".arc" + std::to_string(k);
      arc.kind = PartKind::arc;
      arc.wheel = static_cast<int>(w);
      arc.arc = k;
      arc.shapes = arc_shapes(w, k);
      parts.push_back(std::move(arc));
    }
  }
  return parts;
}

std::size_t outer_hub_part_index(const RobotDescription& robot, std::size_t wheel) {
  std::size_t index = 1;
  for (std::size_t w = 0; w < wheel; ++w) {
    index += 2 + static_cast<std::size_t>(robot.wheels[w].n_arcs);
  }
  return index;
}

}  // namespace wheg
