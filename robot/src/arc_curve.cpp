#include <cmath>
#include <numbers>

#include <wheg/robot/arc_curve.hpp>

namespace wheg::kin {

Vec2 arc_local(const ArcJoints& joints, Vec2 p_m) {
  const double dx = joints.P.x - joints.A.x;
  const double dy = joints.P.y - joints.A.y;
  // sqrt rather than std::hypot: hypot's overflow care costs 5x and these are millimetres.
  const double len = std::sqrt(dx * dx + dy * dy);
  const Vec2 ex{dx / len, dy / len};
  const Vec2 ey{-ex.y, ex.x};
  const Vec2 r{p_m.x - joints.A.x, p_m.y - joints.A.y};
  return {r.x * ex.x + r.y * ex.y, r.x * ey.x + r.y * ey.y};
}

Expected<std::vector<Vec2>> arc_curve(const FourBar& fb, int segments) {
  auto joints = arc_fk(fb, HubAngles{0.0, rolling_offset_rad(fb)});
  if (!joints) return joints.error();
  // The rim between A and P: P lies clockwise of A (the arc trails the rotation).
  const double a0 = std::atan2(joints->A.y, joints->A.x);
  double a1 = std::atan2(joints->P.y, joints->P.x);
  while (a1 > a0) a1 -= 2.0 * std::numbers::pi;
  const double r = std::hypot(joints->A.x, joints->A.y);
  std::vector<Vec2> curve;
  curve.reserve(static_cast<std::size_t>(segments) + 1);
  for (int i = 0; i <= segments; ++i) {
    const double a = a0 + (a1 - a0) * i / segments;
    Vec2 p{r * std::cos(a), r * std::sin(a)};
    if (i == segments) p = joints->P;  // exactly the tip, whatever the rim radius
    curve.push_back(arc_local(*joints, p));
  }
  return curve;
}

}  // namespace wheg::kin
