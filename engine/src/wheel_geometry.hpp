#pragma once
// The rigid shape of one arc and where the four-bar puts it (engine-internal; no ODE).
//
// Wheel-plane frame (robot/four_bar.hpp): origin D, x rearward, y up, CCW positive. A
// wheel-plane point (a, b) of wheel w is (D_x - a, D_y, D_z + b) in the chassis frame.

#include <array>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/engine/geometry.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine::detail {

// An arc as a rigid body in its own 2-D frame (robot/arc_curve.hpp): origin A, x along
// A->P, y 90 deg CCW of x.
struct ArcTemplate {
  std::vector<kin::Vec2> curve;  // A .. P, the capsule chain's joints (kin::arc_curve)
  kin::Vec2 b_local{};           // the link pivot B
  kin::Vec2 com_local{};
  double radius_m = 0.0;  // capsule radius (the tip radius)
  double mass_kg = 0.0;
};

Expected<ArcTemplate> make_arc_template(const FourBar& fb, double arc_mass_kg, int segments);

// A 2-D frame placed in the wheel plane.
struct Frame2 {
  kin::Vec2 origin{};
  kin::Vec2 ex{1.0, 0.0};
  kin::Vec2 ey{0.0, 1.0};
  kin::Vec2 apply(kin::Vec2 local) const {
    return {origin.x + local.x * ex.x + local.y * ey.x, origin.y + local.x * ex.y + local.y * ey.y};
  }
  double angle_rad() const;
};

// Arc 0's joints against the offset e (hubs {0, e}), tabulated over the working range and
// interpolated linearly: the reduced model asks for them every step, and the exact FK's
// circle intersections and inverse trigonometry dominated its cost. With 4096 samples the
// interpolation error is below 1e-8 m.
class ArcTable {
 public:
  static Expected<ArcTable> build(const FourBar& fb, double e_lo_rad, double e_hi_rad);
  kin::ArcJoints at(double e_rad) const;

 private:
  double e_lo_ = 0.0;
  double step_ = 1.0;
  std::vector<kin::ArcJoints> samples_;
};

// The arc frame for joint positions from the FK.
Frame2 arc_frame(const kin::ArcJoints& joints);

// Wheel-plane point -> chassis frame, for a wheel centred at d_body_m.
inline Vec3 chassis_from_plane(const std::array<double, 3>& d_body_m, kin::Vec2 p) {
  return {d_body_m[0] - p.x, d_body_m[1], d_body_m[2] + p.y};
}
// Wheel-plane vector -> chassis-frame vector.
inline Vec3 chassis_dir_from_plane(kin::Vec2 v) {
  return {-v.x, 0.0, v.y};
}
// Chassis-frame vector -> wheel-plane vector (the lateral component dropped).
inline kin::Vec2 plane_from_chassis_dir(const Vec3& v) {
  return {-v[0], v[2]};
}
inline double cross2(kin::Vec2 a, kin::Vec2 b) {
  return a.x * b.y - a.y * b.x;
}

// Lowest point (y minus the capsule radius) of all arcs of a wheel at the given hubs.
Expected<double> wheel_lowest_m(const FourBar& fb, int n_arcs, const ArcTemplate& arc,
                                const kin::HubAngles& hubs);

// Torque on the inner hub [N m] (wheel-plane CCW) from a force at a point of an arc, both
// in the wheel plane: moment balance of the arc about A gives the link tension, the link
// pulls C towards B. The rest of the force's moment goes to the outer hub.
double inner_hub_torque(const kin::ArcJoints& j, kin::Vec2 point_m, kin::Vec2 force_n);

}  // namespace wheg::engine::detail
