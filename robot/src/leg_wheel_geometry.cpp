// Eqs. 1-2: an n-arc wheel of radius r whose arcs swing out to stand on their tips.

#include <cmath>
#include <numbers>

#include <wheg/robot/leg_wheel_geometry.hpp>

namespace wheg::kin {

LegWheelGeometry leg_wheel_geometry(int n_arcs, double radius) {
  const double alpha = 2.0 * std::numbers::pi / n_arcs;  // arc angle
  LegWheelGeometry g;
  g.arc_length = std::sqrt(2.0 * radius * radius * (1.0 - std::cos(alpha)));  // the chord
  g.step_length = 2.0 * (radius + g.arc_length) * std::sin(0.5 * alpha);
  g.h_min = (radius + g.arc_length) * std::cos(0.5 * alpha);
  g.h_max = radius + g.arc_length;
  return g;
}

}  // namespace wheg::kin
