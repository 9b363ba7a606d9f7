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

Vec3 RobotModel::start_axle_world(const ModelSetup& setup) {
  return math::rotate(setup.q_world_chassis, {0.0, 1.0, 0.0});
}

void RobotModel::place_at_start(dBodyID body, const ModelSetup& setup, const Vec3& p_world_m) {
  dBodySetPosition(body, p_world_m[0], p_world_m[1], p_world_m[2]);
  const dQuaternion q{setup.q_world_chassis[0], setup.q_world_chassis[1], setup.q_world_chassis[2],
                      setup.q_world_chassis[3]};
  dBodySetQuaternion(body, q);
}

void RobotModel::build_chassis(const ModelSetup& setup) {
  const Chassis& c = setup.robot->chassis;
  chassis_ = dBodyCreate(setup.world);
  dMass m;
  dMassSetBoxTotal(&m, c.mass_kg, c.size_m[0], c.size_m[1], c.size_m[2]);
  dBodySetMass(chassis_, &m);
  place_at_start(chassis_, setup, setup.p_world_chassis_m);
  dGeomID box = dCreateBox(setup.space, c.size_m[0], c.size_m[1], c.size_m[2]);
  dGeomSetBody(box, chassis_);
  GeomTag tag;
  tag.kind = GeomTag::Kind::chassis;
  dGeomSetData(box, new_tag(tag));
  register_body(chassis_, "chassis");
}

void RobotModel::set_parts(
    const RobotDescription& robot,
    const std::array<std::vector<std::vector<PartShape>>, kWheelCount>& arc_shapes) {
  parts_ = robot_parts(robot, [&arc_shapes](std::size_t wheel, int arc) {
    return arc_shapes[wheel][static_cast<std::size_t>(arc)];
  });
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
  for (const kin::Vec2& p : arc.curve) {
    chain.points_c.push_back(chassis_from_plane(d_body_m, f.apply(p)));
  }
  // About the chassis origin: subtracting a zero origin leaves every midpoint's bits as
  // they are, which the physics (geom offsets, masses) relies on.
  chain.capsules_c = capsule_chain(chain.points_c, {0.0, 0.0, 0.0}, arc.radius_m);
  chain.com_c = chassis_from_plane(d_body_m, f.apply(arc.com_local));
  return chain;
}

std::vector<PartShape> arc_part_shapes(const CapsuleChain& chain, double radius_m) {
  return capsule_chain(chain.points_c, chain.com_c, radius_m);
}

kin::ArcJoints rotate_joints(const kin::ArcJoints& j, double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  auto r = [c, s](kin::Vec2 p) { return kin::Vec2{c * p.x - s * p.y, s * p.x + c * p.y}; };
  return {r(j.A), r(j.B), r(j.C), r(j.P)};
}

}  // namespace wheg::engine::detail
