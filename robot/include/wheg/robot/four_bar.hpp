#pragma once
// The leg-wheel four-bar of Fig. 3(b) as plane geometry (circle intersections); FK and IK
// come from the same construction, on one explicitly chosen assembly branch.
//
// Wheel-plane frame: origin at the wheel centre D, y up, x pointing REARWARD, angles
// counter-clockwise. A positive hub angle then rolls the robot forward, the same sign as
// RobotState's hub angles (rotation about the chassis' +y, its left axis).
//
// Assembly branch (facts.md 3.2, documented in docs/kinematics.md): B lies on the arc at
// alpha_AB from the A->P direction on the side that lets the linkage close, the arc trails
// the forward rotation (P lies clockwise of A), and C takes the intersection that makes the
// hub offset e = phi_I - phi_O fall monotonically as the tip moves out over the working
// range [reach_min, reach_max].

#include <array>

#include <wheg/core/expected.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// Joint positions of one arc, in the wheel-plane frame [m].
struct ArcJoints {
  Vec2 A, B, C, P;
};

struct HubAngles {
  double outer_rad = 0.0;  // phi_O
  double inner_rad = 0.0;  // phi_I (inner hub or planet carrier)
  double offset_rad() const { return inner_rad - outer_rad; }
};

// The part of the linkage's motion used for driving, where e(reach) is strictly monotonic
// (falling). Both ends are closed forms: reach_min where A, B, C are collinear (the inner
// hub's dead point, e at its maximum), reach_max at the first of the toggle (D, C, B
// collinear) and the arc pointing straight out (|DP| = DA + AP). Table V: [37.233, 127.273]
// mm, offsets [+67.84, -10.39] deg.
struct WorkingRange {
  double reach_min_m = 0.0;  // |DP| at the most folded usable configuration
  double reach_max_m = 0.0;  // |DP| fully extended (DA + AP or the toggle, whichever first)
  double offset_at_reach_min_rad = 0.0;  // the largest offset
  double offset_at_reach_max_rad = 0.0;  // the smallest offset
};

// Closed form, no allocation (a few hundred nanoseconds).
WorkingRange working_range(const FourBar& fb);

// Checks (by sampling, not real-time) that a linkage assembles on this branch over its
// working range, that e falls strictly there and that FK and IK agree. Table V and the
// authors' two wheel variants pass; use it to vet other descriptions.
Status validate_four_bar(const FourBar& fb);

// Arc 0 of a wheel whose outer hub is at phi_O and inner hub at phi_I. The offset
// phi_I - phi_O is taken modulo 2 pi (hinge angles that wrap at +/- pi are fine). Error when
// the offset lies outside the working range. No allocation on success.
Expected<ArcJoints> arc_fk(const FourBar& fb, const HubAngles& hubs);

// Arc k (0..n-1) of the wheel: arc 0 rotated by 2 pi k / n.
Expected<ArcJoints> arc_fk(const FourBar& fb, int n_arcs, int k, const HubAngles& hubs);

// Hub angles that put arc 0's tip centre at `tip_m`: outer_rad in (-pi, pi], inner_rad =
// outer_rad + offset. Error (naming the reach range) when |tip_m| is outside the working
// range. No allocation on success.
Expected<HubAngles> arc_ik(const FourBar& fb, Vec2 tip_m);

// Tip-centre distance |DP| for a hub offset, and back (closed forms, no allocation on
// success; offset_for_reach falls strictly as the reach grows).
Expected<double> reach_for_offset(const FourBar& fb, double offset_rad);
Expected<double> offset_for_reach(const FourBar& fb, double reach_m);

// Offset with the arcs collapsed onto the rim: the tip centre on the circle of the arc
// pivots, |DP| = DA (clamped into the working range). The `rolling` wheel mode; Table V:
// 1.1046 rad (63.29 deg), A->P at 2 pi - acos(-AP / (2 DA)) from D->A.
double rolling_offset_rad(const FourBar& fb);

}  // namespace wheg::kin
