#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include <wheg/hardware/robot_parts.hpp>
#include <wheg/robot/four_bar.hpp>

namespace wheg::hardware {
namespace {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;

constexpr int kArcSegments = 3;  // capsules per arc, as the engine draws them

// Rotation about the chassis' +y (the wheel axle): a positive angle rolls the robot forward,
// the same as a counter-clockwise turn in the four-bar's wheel plane.
Quat about_y(double angle_rad) {
  return {std::cos(0.5 * angle_rad), 0.0, std::sin(0.5 * angle_rad), 0.0};
}

Quat axis_angle(const Vec3& unit_axis, double angle_rad) {
  const double s = std::sin(0.5 * angle_rad);
  return {std::cos(0.5 * angle_rad), s * unit_axis[0], s * unit_axis[1], s * unit_axis[2]};
}

// The rotation taking local z to the direction `d` (non-zero).
Quat z_to(const Vec3& d) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double c = d[2] / n;
  if (c > 1.0 - 1e-12) return {1.0, 0.0, 0.0, 0.0};
  if (c < -1.0 + 1e-12) return {0.0, 1.0, 0.0, 0.0};
  Vec3 axis{-d[1] / n, d[0] / n, 0.0};  // z x d
  const double a = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1]);
  axis = {axis[0] / a, axis[1] / a, 0.0};
  return axis_angle(axis, std::acos(c));
}

// A point (x rearward, y up) of the wheel plane as a chassis-frame vector.
Vec3 chassis_dir(kin::Vec2 v) {
  return {-v.x, 0.0, v.y};
}

// Local coordinates of a wheel-plane point in the arc frame (origin A, x along A->P).
kin::Vec2 arc_local(const kin::ArcJoints& j, kin::Vec2 p) {
  const double dx = j.P.x - j.A.x;
  const double dy = j.P.y - j.A.y;
  const double len = std::sqrt(dx * dx + dy * dy);
  const kin::Vec2 ex{dx / len, dy / len};
  const kin::Vec2 ey{-ex.y, ex.x};
  const kin::Vec2 r{p.x - j.A.x, p.y - j.A.y};
  return {r.x * ex.x + r.y * ex.y, r.x * ey.x + r.y * ey.y};
}

double arc_angle(const kin::ArcJoints& j) {
  return std::atan2(j.P.y - j.A.y, j.P.x - j.A.x);
}

PartShape hub_shape(double radius_m) {
  PartShape s;  // a thin disc with its axis along the axle (y)
  s.shape = "cylinder";
  s.radius_m = radius_m;
  s.length_m = 0.01;
  s.q = axis_angle({1.0, 0.0, 0.0}, -0.5 * std::numbers::pi);
  return s;
}

nlohmann::json shape_json(const PartShape& s) {
  nlohmann::json j{{"shape", s.shape}, {"p", s.p_m}, {"q", s.q}};
  if (s.shape == "box") {
    j["size_m"] = s.size_m;
  } else {
    j["radius_m"] = s.radius_m;
    j["length_m"] = s.length_m;
  }
  return j;
}

}  // namespace

Expected<RobotParts> RobotParts::build(const RobotDescription& robot) {
  RobotParts out;
  out.robot_ = robot;
  RobotPart chassis{"chassis", "chassis", -1, -1, {}};
  PartShape box;
  box.shape = "box";
  box.size_m = robot.chassis.size_m;
  chassis.shapes.push_back(box);
  out.parts_.push_back(std::move(chassis));

  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const auto& module = robot.wheels[w];
    const FourBar& fb = module.four_bar;
    const int wi = static_cast<int>(w);
    const std::string prefix = "wheel" + std::to_string(w);
    out.parts_.push_back({prefix + ".outer_hub", "outer_hub", wi, -1, {hub_shape(fb.DA_m)}});
    out.parts_.push_back({prefix + ".inner_hub", "inner_hub", wi, -1, {hub_shape(fb.DC_m)}});

    // The arc's rigid shape: the rim (radius DA about D) from A to P in the collapsed pose,
    // so that a collapsed wheel is round (the engine's arc template).
    auto j = kin::arc_fk(fb, kin::HubAngles{0.0, kin::rolling_offset_rad(fb)});
    if (!j) return Error{j.error().message, "robot.wheels[" + std::to_string(w) + "].four_bar"};
    const double a0 = std::atan2(j->A.y, j->A.x);
    double a1 = std::atan2(j->P.y, j->P.x);
    while (a1 > a0) a1 -= 2.0 * std::numbers::pi;
    const double r = std::hypot(j->A.x, j->A.y);
    std::vector<Vec3> curve;  // in the part frame: local (x, y) -> (-x, 0, y)
    for (int i = 0; i <= kArcSegments; ++i) {
      const double a = a0 + (a1 - a0) * i / kArcSegments;
      kin::Vec2 p{r * std::cos(a), r * std::sin(a)};
      if (i == kArcSegments) p = j->P;
      curve.push_back(chassis_dir(arc_local(*j, p)));
    }
    std::vector<PartShape> capsules;
    for (std::size_t i = 1; i < curve.size(); ++i) {
      const Vec3 d{curve[i][0] - curve[i - 1][0], 0.0, curve[i][2] - curve[i - 1][2]};
      PartShape c;
      c.shape = "capsule";
      c.radius_m = fb.tip_radius_m;
      c.length_m = std::sqrt(d[0] * d[0] + d[2] * d[2]);
      c.p_m = {0.5 * (curve[i][0] + curve[i - 1][0]), 0.0, 0.5 * (curve[i][2] + curve[i - 1][2])};
      c.q = z_to(d);
      capsules.push_back(c);
    }
    for (int k = 0; k < module.n_arcs; ++k) {
      out.parts_.push_back({prefix + ".arc" + std::to_string(k), "arc", wi, k, capsules});
    }
  }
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
    out[index++] = PartPose{d, about_y(h.outer_rad)};
    out[index++] = PartPose{d, about_y(h.inner_rad)};
    for (int k = 0; k < module.n_arcs; ++k, ++index) {
      auto j = kin::arc_fk(module.four_bar, module.n_arcs, k, h);
      if (!j) continue;  // outside the working range: keep what the caller had
      const Vec3 a = chassis_dir(j->A);
      out[index] = PartPose{{d[0] + a[0], d[1], d[2] + a[2]}, about_y(arc_angle(*j))};
    }
  }
}

std::string hardware_scene_json(const RobotParts& parts, const std::string& name,
                                std::uint64_t revision) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& part : parts.parts()) {
    nlohmann::json shapes = nlohmann::json::array();
    for (const auto& s : part.shapes) shapes.push_back(shape_json(s));
    list.push_back({{"name", part.name},
                    {"kind", part.kind},
                    {"wheel", part.wheel},
                    {"arc", part.arc},
                    {"shapes", shapes}});
  }
  return nlohmann::json{{"name", name},
                        {"revision", revision},
                        {"fidelity", "hardware"},
                        {"terrain", {{"kind", "plane"}}},
                        {"obstacles", nlohmann::json::array()},
                        {"parts", list}}
      .dump();
}

}  // namespace wheg::hardware
