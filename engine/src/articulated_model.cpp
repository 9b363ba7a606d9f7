// Every arc a body: hinged to the outer hub at A, the loop closed to the inner hub by a
// fixed-distance joint from B to C (one row instead of a link body and two hinges: about
// 7x cheaper with dWorldStep, facts.md 7). The inner hub is hinged to the outer hub, so
// that its hinge angle is the offset e itself; a velocity-target row on the same axis
// carries the part of the rotor inertia no rigid body can (see drivetrain.hpp).
//
// The outer hub sits on the chassis either on a rigid hinge or on an explicit bushing
// (scene.hpp, AxleModel): without a joint to the chassis each wheel is an ODE island of its
// own, and dWorldStep factors four small systems instead of one large one. With a
// suspension (suspension.hpp) the hub's seat is the slider's carriage, not the chassis.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <wheg/core/rotation.hpp>
#include <wheg/robot/four_bar.hpp>

#include "robot_model.hpp"
#include "suspension.hpp"

namespace wheg::engine::detail {
namespace {

// Keeps the offset off the linkage's dead point and toggle (the ends of the working range).
constexpr double kStopMargin_rad = 0.01;
constexpr double kHubThickness_m = 0.01;

void set_mass(dBodyID body, dMass m) {
  dMassTranslate(&m, -m.c[0], -m.c[1], -m.c[2]);  // ODE wants the centre of mass at the origin
  dBodySetMass(body, &m);
}

dMass hub_mass(double mass_kg, double radius_m, double extra_axial_kg_m2) {
  dMass m;
  dMassSetCylinderTotal(&m, mass_kg, 2, radius_m, kHubThickness_m);
  m.I[1 * 4 + 1] += extra_axial_kg_m2;
  return m;
}

class ArticulatedModel final : public RobotModel {
 public:
  Status build(const ModelSetup& setup);
  void apply_hub_torques(const std::array<double, kHubCount>& q_hub_nm) override;
  void after_step(const std::vector<ContactRecord>& contacts) override;
  double loop_error_m() const override;
  double axle_error_m() const override;
  void part_poses(std::vector<Pose>& out) const override;
  double suspension_travel_m(std::size_t wheel) const override {
    const auto& s = wheels_[wheel].suspension;
    return s ? s->travel_m() : 0.0;
  }

 private:
  struct Wheel {
    dBodyID outer = nullptr;
    dBodyID inner = nullptr;
    dJointID outer_hinge = nullptr;  // outer hub - chassis: theta
    dJointID inner_hinge = nullptr;  // inner hub - outer hub: e - e0, with the range stops
    dJointID inertia_row = nullptr;  // inner hub - outer hub: rotor inertia on e
    std::vector<dBodyID> arcs;
    std::vector<dJointID> arc_hinges;
    std::vector<dJointID> links;
    double phi_o0 = 0.0;
    double e0 = 0.0;
    double cb_m = 0.0;
    AngleUnwrap theta;
    dBodyID seat = nullptr;          // what the outer hub sits on: chassis or carriage
    std::array<double, 3> d_body{};  // the hub's seat (the wheel centre) in the seat's frame
    std::optional<SliderSuspension> suspension;
  };
  void apply_bushing(Wheel& wh, double q_theta_nm);
  double theta_raw(const Wheel& wh) const;
  double theta_rate(const Wheel& wh) const;

  std::array<Wheel, kWheelCount> wheels_{};
  bool bushing_ = false;
  PhysicsParams physics_{};
};

Status ArticulatedModel::build(const ModelSetup& setup) {
  physics_ = setup.physics;
  bushing_ = physics_.axle == AxleModel::bushing;
  build_chassis(setup);
  std::array<std::vector<std::vector<PartShape>>, kWheelCount> arc_shapes;
  const Vec3 axis = start_axle_world(setup);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const WheelModule& module = setup.robot->wheels[w];
    const FourBar& fb = module.four_bar;
    const WheelDrivetrain& dt = setup.drivetrain->wheel(w);
    const ArcTemplate& tmpl = setup.arcs[w];
    Wheel& wh = wheels_[w];
    wh.phi_o0 = setup.hubs[w].outer_rad;
    wh.e0 = setup.hubs[w].offset_rad();
    wh.cb_m = fb.CB_m;
    const Vec3 d = world_point(setup, module.p_body_wheel_m);
    const std::string prefix = "wheel" + std::to_string(w);

    // Rotor inertia (drivetrain.hpp): the carrier carries the rolling-offset cross term up
    // to the whole rolling inertia, the outer hub the rest of the rolling inertia, the
    // velocity row the rest of the offset inertia.
    const double d_inner = std::clamp(dt.cross_kg_m2, 0.0, dt.rolling_kg_m2);
    const double d_outer = dt.rolling_kg_m2 - d_inner;
    const double a_offset = std::max(0.0, dt.offset_kg_m2 - d_inner);

    wh.outer = dBodyCreate(setup.world);
    set_mass(wh.outer, hub_mass(module.outer_hub_mass_kg, fb.DA_m, d_outer));
    place_at_start(wh.outer, setup, d);
    register_body(wh.outer, prefix + ".outer_hub");

    wh.inner = dBodyCreate(setup.world);
    set_mass(wh.inner, hub_mass(module.inner_hub_mass_kg, fb.DC_m, d_inner));
    place_at_start(wh.inner, setup, d);
    register_body(wh.inner, prefix + ".inner_hub");

    wh.seat = chassis_;
    wh.d_body = module.p_body_wheel_m;
    if (module.suspension) {
      wh.suspension = SliderSuspension::build(setup, chassis_, module, d);
      wh.seat = wh.suspension->carriage();
      wh.d_body = {0.0, 0.0, 0.0};  // the carriage sits at the wheel centre
      register_body(wh.seat, prefix + ".carriage");
    }
    if (!bushing_) {
      wh.outer_hinge = dJointCreateHinge(setup.world, nullptr);
      dJointAttach(wh.outer_hinge, wh.outer, wh.seat);
      dJointSetHingeAnchor(wh.outer_hinge, d[0], d[1], d[2]);
      dJointSetHingeAxis(wh.outer_hinge, axis[0], axis[1], axis[2]);
    }

    const kin::WorkingRange range = kin::working_range(fb);
    wh.inner_hinge = dJointCreateHinge(setup.world, nullptr);
    dJointAttach(wh.inner_hinge, wh.inner, wh.outer);
    dJointSetHingeAnchor(wh.inner_hinge, d[0], d[1], d[2]);
    dJointSetHingeAxis(wh.inner_hinge, axis[0], axis[1], axis[2]);
    dJointSetHingeParam(wh.inner_hinge, dParamLoStop,
                        range.offset_at_reach_max_rad + kStopMargin_rad - wh.e0);
    dJointSetHingeParam(wh.inner_hinge, dParamHiStop,
                        range.offset_at_reach_min_rad - kStopMargin_rad - wh.e0);
    dJointSetHingeParam(wh.inner_hinge, dParamStopERP, 0.2);
    dJointSetHingeParam(wh.inner_hinge, dParamStopCFM, 1e-6);

    if (a_offset > 0.0) {
      // lambda = (vel - J v') / CFM: with vel the rate at the start of the step and
      // CFM = h / a, the row's torque is -a (de/dt' - de/dt) / h, an inertia a on e.
      wh.inertia_row = dJointCreateAMotor(setup.world, nullptr);
      dJointAttach(wh.inertia_row, wh.inner, wh.outer);
      dJointSetAMotorMode(wh.inertia_row, dAMotorUser);
      dJointSetAMotorNumAxes(wh.inertia_row, 1);
      dJointSetAMotorAxis(wh.inertia_row, 0, 1, axis[0], axis[1], axis[2]);
      dJointSetAMotorParam(wh.inertia_row, dParamFMax, dInfinity);
      dJointSetAMotorParam(wh.inertia_row, dParamCFM, setup.step_s / a_offset);
      dJointSetAMotorParam(wh.inertia_row, dParamVel, 0.0);
    }

    auto base = kin::arc_fk(fb, kin::HubAngles{0.0, wh.e0});
    if (!base) return base.error();
    for (int k = 0; k < module.n_arcs; ++k) {
      const kin::ArcJoints j =
          rotate_joints(*base, wh.phi_o0 + 2.0 * std::numbers::pi * k / module.n_arcs);
      const CapsuleChain chain = place_arc(module.p_body_wheel_m, tmpl, j);
      const Vec3 com = world_point(setup, chain.com_c);
      dBodyID arc = dBodyCreate(setup.world);
      double total_len = 0.0;
      for (const PartShape& capsule : chain.capsules_c) total_len += capsule.length_m;
      dMass m;
      dMassSetZero(&m);
      for (const PartShape& capsule : chain.capsules_c) {
        dMass ms;
        dMassSetCapsuleTotal(&ms, tmpl.mass_kg * capsule.length_m / total_len, 3, tmpl.radius_m,
                             capsule.length_m);
        dMatrix3 r;
        const dQuaternion qs{capsule.q[0], capsule.q[1], capsule.q[2], capsule.q[3]};
        dRfromQ(r, qs);
        dMassRotate(&ms, r);
        const Vec3 off = math::sub(capsule.p_m, chain.com_c);
        dMassTranslate(&ms, off[0], off[1], off[2]);
        dMassAdd(&m, &ms);
      }
      set_mass(arc, m);
      place_at_start(arc, setup, com);
      GeomTag tag;
      tag.kind = GeomTag::Kind::arc;
      tag.wheel = static_cast<int>(w);
      tag.arc = k;
      tag.arc_index = static_cast<int>(arc_contact_count_);
      GeomTag* shared = new_tag(tag);
      for (const PartShape& capsule : chain.capsules_c) {
        dGeomID g = dCreateCapsule(setup.space, tmpl.radius_m, capsule.length_m);
        dGeomSetBody(g, arc);
        const Vec3 c = world_point(setup, capsule.p_m);
        dGeomSetOffsetWorldPosition(g, c[0], c[1], c[2]);
        const Quat qw = math::quat_mul(setup.q_world_chassis, capsule.q);
        const dQuaternion qg{qw[0], qw[1], qw[2], qw[3]};
        dGeomSetOffsetWorldQuaternion(g, qg);
        dGeomSetData(g, shared);
      }
      ++arc_contact_count_;
      register_body(arc, prefix + ".arc" + std::to_string(k));
      arc_shapes[w].push_back(arc_part_shapes(chain, tmpl.radius_m));

      const Vec3 a = world_point(setup, chassis_from_plane(module.p_body_wheel_m, j.A));
      dJointID hinge = dJointCreateHinge(setup.world, nullptr);
      dJointAttach(hinge, arc, wh.outer);
      dJointSetHingeAnchor(hinge, a[0], a[1], a[2]);
      dJointSetHingeAxis(hinge, axis[0], axis[1], axis[2]);

      const Vec3 b = world_point(setup, chassis_from_plane(module.p_body_wheel_m, j.B));
      const Vec3 c = world_point(setup, chassis_from_plane(module.p_body_wheel_m, j.C));
      dJointID link = dJointCreateDBall(setup.world, nullptr);
      dJointAttach(link, arc, wh.inner);
      dJointSetDBallAnchor1(link, b[0], b[1], b[2]);
      dJointSetDBallAnchor2(link, c[0], c[1], c[2]);
      dJointSetDBallDistance(link, fb.CB_m);

      wh.arcs.push_back(arc);
      wh.arc_hinges.push_back(hinge);
      wh.links.push_back(link);
    }
  }
  set_parts(*setup.robot, arc_shapes);
  after_step({});
  return Status::success();
}

void ArticulatedModel::apply_hub_torques(const std::array<double, kHubCount>& q_hub_nm) {
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    Wheel& wh = wheels_[w];
    // Virtual work: Q_O dphi_O + Q_I dphi_I = (Q_O + Q_I) dtheta + Q_I de.
    const double q_theta = q_hub_nm[outer_hub(w)] + q_hub_nm[inner_hub(w)];
    if (wh.suspension) wh.suspension->before_step();
    if (bushing_) {
      apply_bushing(wh, q_theta);
    } else {
      dJointAddHingeTorque(wh.outer_hinge, q_theta);
    }
    dJointAddHingeTorque(wh.inner_hinge, q_hub_nm[inner_hub(w)]);
    if (wh.inertia_row != nullptr) {
      dJointSetAMotorParam(wh.inertia_row, dParamVel, dJointGetHingeAngleRate(wh.inner_hinge));
    }
  }
}

void ArticulatedModel::after_step(const std::vector<ContactRecord>& /*contacts*/) {
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    Wheel& wh = wheels_[w];
    const double theta = wh.theta.update(theta_raw(wh));
    const double theta_rate = this->theta_rate(wh);
    const double e = wh.e0 + dJointGetHingeAngle(wh.inner_hinge);
    const double e_rate = dJointGetHingeAngleRate(wh.inner_hinge);
    hubs_[outer_hub(w)] = {wh.phi_o0 + theta, theta_rate};
    hubs_[inner_hub(w)] = {wh.phi_o0 + theta + e, theta_rate + e_rate};
  }
}

void ArticulatedModel::apply_bushing(Wheel& wh, double q_theta_nm) {
  // Spring-damper between the hub centre and its seat on the chassis, and between the two
  // axle directions; the motor torque about the axle; all as equal and opposite pairs.
  const Quat qc = to_quat(dBodyGetQuaternion(wh.seat));
  const Vec3 arm = math::rotate(qc, wh.d_body);
  const Vec3 seat = math::add(to_vec(dBodyGetPosition(wh.seat)), arm);
  const Vec3 wc = to_vec(dBodyGetAngularVel(wh.seat));
  const Vec3 v_seat = math::add(to_vec(dBodyGetLinearVel(wh.seat)), math::cross(wc, arm));
  const Vec3 dp = math::sub(to_vec(dBodyGetPosition(wh.outer)), seat);
  const Vec3 dv = math::sub(to_vec(dBodyGetLinearVel(wh.outer)), v_seat);
  const Vec3 f = math::add(math::scale(-physics_.axle_stiffness_n_m, dp),
                           math::scale(-physics_.axle_damping_n_s_m, dv));
  dBodyAddForce(wh.outer, f[0], f[1], f[2]);
  dBodyAddForceAtPos(wh.seat, -f[0], -f[1], -f[2], seat[0], seat[1], seat[2]);
  const Vec3 axle_c = math::rotate(qc, {0.0, 1.0, 0.0});
  const Vec3 axle_o = math::rotate(to_quat(dBodyGetQuaternion(wh.outer)), {0.0, 1.0, 0.0});
  const Vec3 dw = math::sub(to_vec(dBodyGetAngularVel(wh.outer)), wc);
  const Vec3 dw_across = math::sub(dw, math::scale(math::dot(dw, axle_c), axle_c));
  Vec3 t = math::add(math::scale(physics_.axle_tilt_stiffness_nm_rad, math::cross(axle_o, axle_c)),
                     math::scale(-physics_.axle_tilt_damping_nm_s_rad, dw_across));
  t = math::add(t, math::scale(q_theta_nm, axle_c));
  dBodyAddTorque(wh.outer, t[0], t[1], t[2]);
  dBodyAddTorque(wh.seat, -t[0], -t[1], -t[2]);
}

double ArticulatedModel::theta_raw(const Wheel& wh) const {
  if (!bushing_) return dJointGetHingeAngle(wh.outer_hinge);
  // The chassis-to-hub rotation's angle about the axle (the unwrapper removes the 2 pi
  // jumps of the quaternion's double cover).
  const Quat rel = math::quat_mul(math::conjugate(to_quat(dBodyGetQuaternion(chassis_))),
                                  to_quat(dBodyGetQuaternion(wh.outer)));
  return 2.0 * std::atan2(rel[2], rel[0]);
}

double ArticulatedModel::theta_rate(const Wheel& wh) const {
  if (!bushing_) return dJointGetHingeAngleRate(wh.outer_hinge);
  const Vec3 axle_c = math::rotate(to_quat(dBodyGetQuaternion(chassis_)), {0.0, 1.0, 0.0});
  return math::dot(
      math::sub(to_vec(dBodyGetAngularVel(wh.outer)), to_vec(dBodyGetAngularVel(chassis_))),
      axle_c);
}

double ArticulatedModel::axle_error_m() const {
  double worst = 0.0;
  for (const Wheel& wh : wheels_) {
    const Quat qc = to_quat(dBodyGetQuaternion(wh.seat));
    const Vec3 pc = to_vec(dBodyGetPosition(wh.seat));
    const Vec3 seat = math::add(pc, math::rotate(qc, wh.d_body));
    worst = std::max(worst, math::norm(math::sub(to_vec(dBodyGetPosition(wh.outer)), seat)));
  }
  return worst;
}

double ArticulatedModel::loop_error_m() const {
  double worst = 0.0;
  for (const Wheel& wh : wheels_) {
    for (std::size_t k = 0; k < wh.arcs.size(); ++k) {
      dVector3 a1;
      dVector3 a2;
      dJointGetHingeAnchor(wh.arc_hinges[k], a1);
      dJointGetHingeAnchor2(wh.arc_hinges[k], a2);
      worst = std::max(worst, math::norm(math::sub(to_vec(a1), to_vec(a2))));
      dJointGetDBallAnchor1(wh.links[k], a1);
      dJointGetDBallAnchor2(wh.links[k], a2);
      worst = std::max(worst, std::fabs(math::norm(math::sub(to_vec(a1), to_vec(a2))) - wh.cb_m));
    }
  }
  return worst;
}

void ArticulatedModel::part_poses(std::vector<Pose>& out) const {
  out.clear();
  out.push_back(body_pose(chassis_));
  for (const Wheel& wh : wheels_) {
    out.push_back(body_pose(wh.outer));
    out.push_back(body_pose(wh.inner));
    for (dBodyID arc : wh.arcs) out.push_back(body_pose(arc));
  }
}

}  // namespace

Expected<std::unique_ptr<RobotModel>> make_articulated_model(const ModelSetup& setup) {
  auto model = std::make_unique<ArticulatedModel>();
  if (auto s = model->build(setup); !s) return s.error();
  return std::unique_ptr<RobotModel>(std::move(model));
}

}  // namespace wheg::engine::detail
