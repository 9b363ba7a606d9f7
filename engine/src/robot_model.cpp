#include "robot_model.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <wheg/core/rotation.hpp>

namespace wheg::engine::detail {
namespace {

// Far beyond anything the robot does (hub speed limit ~28 rad/s, chassis < 2 m/s), well
// short of what a diverging solver reaches within a step or two.
constexpr double kMaxSpeed_m_s = 50.0;
constexpr double kMaxSpin_rad_s = 2000.0;
constexpr double kMaxDistance_m = 1e4;

bool finite3(const dReal* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

Pose body_pose(dBodyID body) {
  Pose p;
  p.p_m = to_vec(dBodyGetPosition(body));
  p.q = to_quat(dBodyGetQuaternion(body));
  return p;
}

std::string RobotModel::check_bodies() const {
  // A NaN spreads through a whole island within one step: name the first body that has it.
  // A runaway is named by the body furthest past its limit, which is where it started.
  double worst = 1.0;
  const std::string* culprit = nullptr;
  std::string what;
  double value = 0.0;
  for (const auto& [body, name] : bodies_) {
    const dReal* p = dBodyGetPosition(body);
    const dReal* q = dBodyGetQuaternion(body);
    const dReal* v = dBodyGetLinearVel(body);
    const dReal* w = dBodyGetAngularVel(body);
    if (!finite3(p) || !std::isfinite(q[0]) || !finite3(q + 1))
      return name + " has a non-finite pose";
    if (!finite3(v) || !finite3(w)) return name + " has a non-finite velocity";
    const double speed2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const double spin2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    const double dist2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    const double ratios[3] = {speed2 / (kMaxSpeed_m_s * kMaxSpeed_m_s),
                              spin2 / (kMaxSpin_rad_s * kMaxSpin_rad_s),
                              dist2 / (kMaxDistance_m * kMaxDistance_m)};
    for (int i = 0; i < 3; ++i) {
      if (ratios[i] > worst) {
        worst = ratios[i];
        culprit = &name;
        what = i == 0 ? " moves at %g m/s" : i == 1 ? " spins at %g rad/s" : " is %g m away";
        value = std::sqrt(i == 0 ? speed2 : i == 1 ? spin2 : dist2);
      }
    }
  }
  if (culprit == nullptr) return {};
  char buf[64];
  std::snprintf(buf, sizeof buf, what.c_str(), value);
  return *culprit + buf;
}

GeomTag* RobotModel::new_tag(GeomTag tag) {
  tags_.push_back(std::make_unique<GeomTag>(tag));
  return tags_.back().get();
}

Vec3 RobotModel::world_point(const ModelSetup& setup, const Vec3& p_chassis_m) const {
  return math::add(setup.p_world_chassis_m, math::rotate(setup.q_world_chassis, p_chassis_m));
}

void RobotModel::build_chassis(const ModelSetup& setup) {
  const Chassis& c = setup.robot->chassis;
  chassis_ = dBodyCreate(setup.world);
  dMass m;
  dMassSetBoxTotal(&m, c.mass_kg, c.size_m[0], c.size_m[1], c.size_m[2]);
  dBodySetMass(chassis_, &m);
  dBodySetPosition(chassis_, setup.p_world_chassis_m[0], setup.p_world_chassis_m[1],
                   setup.p_world_chassis_m[2]);
  const dQuaternion q{setup.q_world_chassis[0], setup.q_world_chassis[1], setup.q_world_chassis[2],
                      setup.q_world_chassis[3]};
  dBodySetQuaternion(chassis_, q);
  dGeomID box = dCreateBox(setup.space, c.size_m[0], c.size_m[1], c.size_m[2]);
  dGeomSetBody(box, chassis_);
  GeomTag tag;
  tag.kind = GeomTag::Kind::chassis;
  dGeomSetData(box, new_tag(tag));
  register_body(chassis_, "chassis");

  PartInfo part;
  part.name = "chassis";
  part.kind = PartKind::chassis;
  part.mass_kg = c.mass_kg;
  Shape s;
  s.kind = ShapeKind::box;
  s.size_m = c.size_m;
  part.shapes.push_back(s);
  parts_.push_back(std::move(part));
}

double AngleUnwrap::update(double raw_rad) {
  value_ += std::remainder(raw_rad - last_raw_, 2.0 * std::numbers::pi);
  last_raw_ = raw_rad;
  return value_;
}

}  // namespace wheg::engine::detail

namespace wheg::engine::detail {

CapsuleChain place_arc(const std::array<double, 3>& d_body_m, const ArcTemplate& arc,
                       const kin::ArcJoints& joints) {
  const Frame2 f = arc_frame(joints);
  CapsuleChain chain;
  for (std::size_t i = 1; i < arc.curve.size(); ++i) {
    const Vec3 a = chassis_from_plane(d_body_m, f.apply(arc.curve[i - 1]));
    const Vec3 b = chassis_from_plane(d_body_m, f.apply(arc.curve[i]));
    const Vec3 d = math::sub(b, a);
    chain.centre_c.push_back(math::scale(0.5, math::add(a, b)));
    chain.q_c.push_back(math::quat_z_to(d));
    chain.length_m.push_back(math::norm(d));
  }
  chain.com_c = chassis_from_plane(d_body_m, f.apply(arc.com_local));
  return chain;
}

PartInfo arc_part(int wheel, int arc, const ArcTemplate& t, const CapsuleChain& chain) {
  PartInfo part;
  part.name = "wheel" + std::to_string(wheel) + ".arc" + std::to_string(arc);
  part.kind = PartKind::arc;
  part.wheel = wheel;
  part.arc = arc;
  part.mass_kg = t.mass_kg;
  for (std::size_t i = 0; i < chain.centre_c.size(); ++i) {
    Shape s;
    s.kind = ShapeKind::capsule;
    s.radius_m = t.radius_m;
    s.length_m = chain.length_m[i];
    s.pose.p_m = math::sub(chain.centre_c[i], chain.com_c);
    s.pose.q = chain.q_c[i];
    part.shapes.push_back(s);
  }
  return part;
}

PartInfo hub_part(int wheel, PartKind kind, double radius_m, double mass_kg) {
  PartInfo part;
  part.name =
      "wheel" + std::to_string(wheel) + (kind == PartKind::outer_hub ? ".outer_hub" : ".inner_hub");
  part.kind = kind;
  part.wheel = wheel;
  part.mass_kg = mass_kg;
  Shape s;  // visual only: hubs do not collide
  s.kind = ShapeKind::cylinder;
  s.radius_m = radius_m;
  s.length_m = 0.01;
  s.pose.q = math::quat_axis_angle({1.0, 0.0, 0.0}, -0.5 * std::numbers::pi);  // axis along y
  part.shapes.push_back(s);
  return part;
}

kin::ArcJoints rotate_joints(const kin::ArcJoints& j, double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  auto r = [c, s](kin::Vec2 p) { return kin::Vec2{c * p.x - s * p.y, s * p.x + c * p.y}; };
  return {r(j.A), r(j.B), r(j.C), r(j.P)};
}

}  // namespace wheg::engine::detail
