// The arcs are collision shapes on the outer hub, moved each step to where the four-bar FK
// puts them for the current offset e; e itself is a one-degree-of-freedom model integrated
// here. Generalized coordinates theta (the outer hub) and e, with the same inertia as the
// articulated model (drivetrain.hpp):
//   [m_tt m_c; m_c m_ee] [dw/dt; d2e/dt2] = [Q_theta + tau_contact; Q_e + tau_inner]
// ODE integrates theta with the outer hub body (inertia m_tt about the axle, plus the
// explicit -m_c d2e/dt2 of the last step); tau_inner is the contact load that the links
// carry to the inner hub, from the statics of each arc. With a suspension
// (suspension.hpp) the outer hub is hinged to the slider's carriage, not the chassis.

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

constexpr double kStopMargin_rad = 0.01;
constexpr double kHubThickness_m = 0.01;
constexpr std::size_t kMaxChain = 8;  // capsule chain points an arc

double cylinder_axial(double mass_kg, double radius_m) {
  return 0.5 * mass_kg * radius_m * radius_m;
}

class ReducedModel final : public RobotModel {
 public:
  Status build(const ModelSetup& setup);
  void apply_hub_torques(const std::array<double, kHubCount>& q_hub_nm) override;
  void before_collide() override;
  void after_step(const std::vector<ContactRecord>& contacts) override;
  double loop_error_m() const override { return 0.0; }
  double axle_error_m() const override {
    double worst = 0.0;
    for (const Wheel& wh : wheels_) {
      dVector3 a1;
      dVector3 a2;
      dJointGetHingeAnchor(wh.hinge, a1);
      dJointGetHingeAnchor2(wh.hinge, a2);
      worst = std::max(worst, math::norm(math::sub(to_vec(a1), to_vec(a2))));
    }
    return worst;
  }
  void part_poses(std::vector<Pose>& out) const override;
  double suspension_travel_m(std::size_t wheel) const override {
    const auto& s = wheels_[wheel].suspension;
    return s ? s->travel_m() : 0.0;
  }

 private:
  struct Wheel {
    dBodyID outer = nullptr;
    dJointID hinge = nullptr;
    std::vector<dGeomID> geoms;  // arc-major, kSegments a piece
    std::vector<double> beta0;   // arc frame angles at start (part poses)
    struct Turn {
      double c = 1.0;
      double s = 0.0;
    };
    std::vector<Turn> arc_turns;  // arc k = arc 0 turned by phi_O0 + 2 pi k / n
    kin::ArcJoints base{};        // arc 0 at hubs {0, e}
    double phi_o0 = 0.0;
    double e0 = 0.0;
    double e = 0.0;
    double e_rate = 0.0;
    double e_accel = 0.0;
    double e_lo = 0.0;
    double e_hi = 0.0;
    double q_e = 0.0;
    double m_c = 0.0;
    double m_ee = 0.0;
    double omega_prev = 0.0;
    AngleUnwrap theta;
    ArcTable table;
    std::optional<SliderSuspension> suspension;
  };
  void update_base(Wheel& wh, std::size_t w) const;
  double axial_rate(const Wheel& wh) const;

  const RobotDescription* robot_ = nullptr;
  std::array<ArcTemplate, kWheelCount> arcs_{};
  double h_ = 0.001;
  std::array<Wheel, kWheelCount> wheels_{};
};

Status ReducedModel::build(const ModelSetup& setup) {
  robot_ = setup.robot;
  arcs_ = setup.arcs;
  h_ = setup.step_s;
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
    wh.e = wh.e0;
    const kin::WorkingRange range = kin::working_range(fb);
    wh.e_lo = range.offset_at_reach_max_rad + kStopMargin_rad;
    wh.e_hi = range.offset_at_reach_min_rad - kStopMargin_rad;
    auto table = ArcTable::build(fb, wh.e_lo, wh.e_hi);
    if (!table) return table.error();
    wh.table = std::move(table).value();
    const Vec3 d = world_point(setup, module.p_body_wheel_m);
    const std::string prefix = "wheel" + std::to_string(w);

    // The same split of the rotor inertia as the articulated model.
    const double d_inner = std::clamp(dt.cross_kg_m2, 0.0, dt.rolling_kg_m2);
    const double a_offset = std::max(0.0, dt.offset_kg_m2 - d_inner);
    const double inner_axial = cylinder_axial(module.inner_hub_mass_kg, fb.DC_m) + d_inner;
    wh.m_c = inner_axial;
    wh.m_ee = inner_axial + a_offset;

    update_base(wh, w);
    dMass m;
    dMassSetCylinderTotal(&m, module.outer_hub_mass_kg, 2, fb.DA_m, kHubThickness_m);
    dMass mi;
    dMassSetCylinderTotal(&mi, module.inner_hub_mass_kg, 2, fb.DC_m, kHubThickness_m);
    dMassAdd(&m, &mi);
    wh.outer = dBodyCreate(setup.world);
    for (int k = 0; k < module.n_arcs; ++k) {
      const kin::ArcJoints j =
          rotate_joints(wh.base, wh.phi_o0 + 2.0 * std::numbers::pi * k / module.n_arcs);
      const CapsuleChain chain = place_arc({0.0, 0.0, 0.0}, tmpl, j);
      // The arcs' mass as points at their centres (their own inertia is small).
      dMass ma;
      dMassSetSphereTotal(&ma, tmpl.mass_kg, 0.005);
      dMassTranslate(&ma, chain.com_c[0], chain.com_c[1], chain.com_c[2]);
      dMassAdd(&m, &ma);
      wh.beta0.push_back(arc_frame(j).angle_rad());
      const double turn = wh.phi_o0 + 2.0 * std::numbers::pi * k / module.n_arcs;
      wh.arc_turns.push_back({std::cos(turn), std::sin(turn)});
      GeomTag tag;
      tag.kind = GeomTag::Kind::arc;
      tag.wheel = static_cast<int>(w);
      tag.arc = k;
      tag.arc_index = static_cast<int>(arc_contact_count_);
      GeomTag* shared = new_tag(tag);
      for (const PartShape& capsule : chain.capsules_c) {
        dGeomID g = dCreateCapsule(setup.space, tmpl.radius_m, capsule.length_m);
        dGeomSetBody(g, wh.outer);
        dGeomSetData(g, shared);
        wh.geoms.push_back(g);
      }
      ++arc_contact_count_;
      arc_shapes[w].push_back(
          arc_part_shapes(place_arc(module.p_body_wheel_m, tmpl, j), tmpl.radius_m));
    }
    m.I[1 * 4 + 1] += dt.rolling_kg_m2;
    dMassTranslate(&m, -m.c[0], -m.c[1], -m.c[2]);
    dBodySetMass(wh.outer, &m);
    place_at_start(wh.outer, setup, d);
    register_body(wh.outer, prefix + ".outer_hub");

    dBodyID seat = chassis_;
    if (module.suspension) {
      wh.suspension = SliderSuspension::build(setup, chassis_, module, d);
      seat = wh.suspension->carriage();
      register_body(seat, prefix + ".carriage");
    }
    wh.hinge = dJointCreateHinge(setup.world, nullptr);
    dJointAttach(wh.hinge, wh.outer, seat);
    dJointSetHingeAnchor(wh.hinge, d[0], d[1], d[2]);
    dJointSetHingeAxis(wh.hinge, axis[0], axis[1], axis[2]);
  }
  set_parts(*setup.robot, arc_shapes);
  before_collide();
  after_step({});
  for (auto& wh : wheels_) {
    wh.e_accel = 0.0;
    wh.e_rate = 0.0;
    wh.e = wh.e0;
  }
  return Status::success();
}

void ReducedModel::update_base(Wheel& wh, std::size_t /*w*/) const {
  wh.base = wh.table.at(wh.e);
}

double ReducedModel::axial_rate(const Wheel& wh) const {
  dVector3 axis;
  dJointGetHingeAxis(wh.hinge, axis);
  return math::dot(to_vec(dBodyGetAngularVel(wh.outer)), to_vec(axis));
}

void ReducedModel::apply_hub_torques(const std::array<double, kHubCount>& q_hub_nm) {
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    Wheel& wh = wheels_[w];
    if (wh.suspension) wh.suspension->before_step();
    dJointAddHingeTorque(wh.hinge, q_hub_nm[outer_hub(w)] + q_hub_nm[inner_hub(w)]);
    wh.q_e = q_hub_nm[inner_hub(w)];
    dVector3 axis;
    dJointGetHingeAxis(wh.hinge, axis);
    const double t = -wh.m_c * wh.e_accel;
    dBodyAddTorque(wh.outer, t * axis[0], t * axis[1], t * axis[2]);
    wh.omega_prev = axial_rate(wh);
  }
}

void ReducedModel::before_collide() {
  // Per step and wheel: arc 0's chain once in the wheel plane, then turned for each arc by
  // a precomputed rotation; the segment quaternions are half-vector turns about the axle.
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    Wheel& wh = wheels_[w];
    const ArcTemplate& tmpl = arcs_[w];
    const Frame2 f = arc_frame(wh.base);
    std::array<kin::Vec2, kMaxChain> chain{};
    const std::size_t points = std::min(tmpl.curve.size(), kMaxChain);
    for (std::size_t i = 0; i < points; ++i) chain[i] = f.apply(tmpl.curve[i]);
    std::size_t g = 0;
    for (const auto& turn : wh.arc_turns) {
      kin::Vec2 prev{turn.c * chain[0].x - turn.s * chain[0].y,
                     turn.s * chain[0].x + turn.c * chain[0].y};
      for (std::size_t i = 1; i < points; ++i, ++g) {
        const kin::Vec2 next{turn.c * chain[i].x - turn.s * chain[i].y,
                             turn.s * chain[i].x + turn.c * chain[i].y};
        // Wheel plane (a, b) -> outer hub frame (-a, 0, b), D at the origin.
        const double mx = -0.5 * (prev.x + next.x);
        const double mz = 0.5 * (prev.y + next.y);
        double dx = -(next.x - prev.x);
        double dz = next.y - prev.y;
        const double len = std::sqrt(dx * dx + dz * dz);
        dx /= len;
        dz /= len;
        dGeomSetOffsetPosition(wh.geoms[g], mx, 0.0, mz);
        // +z onto (dx, 0, dz) is a turn about y with cos = dz, sin = dx: set the matrix
        // directly (ODE would otherwise convert a quaternion every step).
        const dMatrix3 r{dz, 0.0, dx, 0.0, 0.0, 1.0, 0.0, 0.0, -dx, 0.0, dz, 0.0};
        dGeomSetOffsetRotation(wh.geoms[g], r);
        prev = next;
      }
    }
  }
}

void ReducedModel::after_step(const std::vector<ContactRecord>& contacts) {
  const Quat q_ch = to_quat(dBodyGetQuaternion(chassis_));
  const Vec3 p_ch = to_vec(dBodyGetPosition(chassis_));
  std::array<double, kWheelCount> tau_inner{};
  std::array<double, kWheelCount> turn_c{};
  std::array<double, kWheelCount> turn_s{};
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const double since = hubs_[outer_hub(w)].pos_rad - wheels_[w].phi_o0;
    turn_c[w] = std::cos(since);
    turn_s[w] = std::sin(since);
  }
  for (const ContactRecord& c : contacts) {
    if (c.arc_index < 0 || c.feedback == nullptr) continue;
    const int n = robot_->wheels[0].n_arcs;
    const auto w = static_cast<std::size_t>(c.arc_index / n);
    const int k = c.arc_index % n;
    const Wheel& wh = wheels_[w];
    const WheelModule& module = robot_->wheels[w];
    // The arc in the chassis-fixed wheel plane, as it was during the step: the start
    // turn of arc k, then the outer hub's turn since the start.
    const auto& turn = wh.arc_turns[static_cast<std::size_t>(k)];
    const double c0 = turn_c[w];
    const double s0 = turn_s[w];
    const double rc = c0 * turn.c - s0 * turn.s;
    const double rs = s0 * turn.c + c0 * turn.s;
    auto r = [rc, rs](kin::Vec2 p) { return kin::Vec2{rc * p.x - rs * p.y, rs * p.x + rc * p.y}; };
    const kin::ArcJoints j{r(wh.base.A), r(wh.base.B), r(wh.base.C), r(wh.base.P)};
    // The wheel centre: on the chassis, or on its carriage, which slides.
    const Vec3 d = wh.suspension ? to_vec(dBodyGetPosition(wh.suspension->carriage()))
                                 : math::add(p_ch, math::rotate(q_ch, module.p_body_wheel_m));
    const Vec3 x_c = math::rotate(math::conjugate(q_ch), math::sub(c.p_world_m, d));
    const Vec3 f_c = math::rotate(math::conjugate(q_ch), to_vec(c.feedback->f1));
    tau_inner[w] += inner_hub_torque(j, plane_from_chassis_dir(x_c), plane_from_chassis_dir(f_c));
  }
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    Wheel& wh = wheels_[w];
    const double omega = axial_rate(wh);
    const double alpha = (omega - wh.omega_prev) / h_;
    wh.e_accel = (wh.q_e + tau_inner[w] - wh.m_c * alpha) / wh.m_ee;
    wh.e_rate += h_ * wh.e_accel;
    wh.e += h_ * wh.e_rate;
    if (wh.e < wh.e_lo || wh.e > wh.e_hi) {  // a hard, inelastic stop
      wh.e = std::clamp(wh.e, wh.e_lo, wh.e_hi);
      wh.e_rate = 0.0;
      wh.e_accel = 0.0;  // the stop carries the torque: no reaction reaches the outer hub
    }
    update_base(wh, w);
    const double theta = wh.theta.update(dJointGetHingeAngle(wh.hinge));
    const double theta_rate = dJointGetHingeAngleRate(wh.hinge);
    hubs_[outer_hub(w)] = {wh.phi_o0 + theta, theta_rate};
    hubs_[inner_hub(w)] = {wh.phi_o0 + theta + wh.e, theta_rate + wh.e_rate};
  }
}

void ReducedModel::part_poses(std::vector<Pose>& out) const {
  out.clear();
  out.push_back(body_pose(chassis_));
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const Wheel& wh = wheels_[w];
    const WheelModule& module = robot_->wheels[w];
    const Pose o = body_pose(wh.outer);
    out.push_back(o);
    Pose inner = o;
    inner.q = math::quat_mul(o.q, math::quat_axis_angle({0.0, 1.0, 0.0}, wh.e - wh.e0));
    out.push_back(inner);
    for (int k = 0; k < module.n_arcs; ++k) {
      const kin::ArcJoints j =
          rotate_joints(wh.base, wh.phi_o0 + 2.0 * std::numbers::pi * k / module.n_arcs);
      const CapsuleChain chain = place_arc({0.0, 0.0, 0.0}, arcs_[w], j);
      Pose arc;
      arc.p_m = math::add(o.p_m, math::rotate(o.q, chain.com_c));
      const double turn = arc_frame(j).angle_rad() - wh.beta0[static_cast<std::size_t>(k)];
      arc.q = math::quat_mul(o.q, math::quat_axis_angle({0.0, 1.0, 0.0}, turn));
      out.push_back(arc);
    }
  }
}

}  // namespace

Expected<std::unique_ptr<RobotModel>> make_reduced_model(const ModelSetup& setup) {
  auto model = std::make_unique<ReducedModel>();
  if (auto s = model->build(setup); !s) return s.error();
  return std::unique_ptr<RobotModel>(std::move(model));
}

}  // namespace wheg::engine::detail
