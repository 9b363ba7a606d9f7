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

// The part of the linkage's motion used for driving, where e(reach) is monotonic.
struct WorkingRange {
  double reach_min_m = 0.0;  // |DP| at the most folded usable configuration
  double reach_max_m = 0.0;  // |DP| fully extended (about DA + AP)
  double offset_at_reach_min_rad = 0.0;
  double offset_at_reach_max_rad = 0.0;
};

WorkingRange working_range(const FourBar& fb);

// Arc 0 of a wheel whose outer hub is at phi_O and inner hub at phi_I. Error when the
// offset lies outside the working range.
Expected<ArcJoints> arc_fk(const FourBar& fb, const HubAngles& hubs);

// Arc k (0..n-1) of the wheel: arc 0 rotated by 2 pi k / n.
Expected<ArcJoints> arc_fk(const FourBar& fb, int n_arcs, int k, const HubAngles& hubs);

// Hub angles that put arc 0's tip centre at `tip_m`. Error (naming the reach range) when
// the point is outside the working range.
Expected<HubAngles> arc_ik(const FourBar& fb, Vec2 tip_m);

// Tip-centre distance |DP| for a hub offset, and back.
Expected<double> reach_for_offset(const FourBar& fb, double offset_rad);
Expected<double> offset_for_reach(const FourBar& fb, double reach_m);

// Offset with the arcs collapsed onto the rim (|DP| = DA): the `rolling` wheel mode.
double rolling_offset_rad(const FourBar& fb);

}  // namespace wheg::kin
