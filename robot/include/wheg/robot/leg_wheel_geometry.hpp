#pragma once
// Eqs. 1-2 and Table II: the simplified n-arc wheel, in units of the wheel radius r.

namespace wheg::kin {

struct LegWheelGeometry {
  double arc_length = 0.0;   // L_arc
  double step_length = 0.0;  // L_step
  double h_min = 0.0;        // wheel-centre height, legs extended, between two tips
  double h_max = 0.0;        // wheel-centre height, legs extended, on one tip
};

// n >= 2 arcs, radius r > 0 (same unit out as in). Precondition-checked by the caller.
LegWheelGeometry leg_wheel_geometry(int n_arcs, double radius);

}  // namespace wheg::kin
