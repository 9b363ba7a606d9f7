// Section II-B with the sign fixed (facts.md 3.5). The arc is a three-force body: the tip
// force F at P, the link force at B (the link is a two-force member, so along C - B) and
// the pin reaction at A. Moments about A:
//   AB x (T l) + AP x F = 0,  l = (C - B) / |C - B|,  T > 0 pulls B towards C,
// (the paper prints AB x (T l) = AP x F). The link then pulls C towards B with T, and the
// pin passes T l + F onto the outer hub at A.

#include <cmath>
#include <string>

#include <wheg/robot/statics.hpp>

namespace wheg::kin {
namespace {

double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
Vec2 minus(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}

// Below this sine of the angle between AB and the link the arc's moment cannot be carried
// (the dead point at reach_min): the tension would be unbounded.
constexpr double kMinLeverSine = 1e-9;

}  // namespace

Expected<HubTorques> hub_torques(const FourBar& fb, Vec2 tip_m, Vec2 force_n) {
  auto hubs = arc_ik(fb, tip_m);
  if (!hubs) return hubs.error();
  auto joints = arc_fk(fb, *hubs);
  if (!joints) return joints.error();
  const ArcJoints& j = *joints;
  const Vec2 ab = minus(j.B, j.A);
  const Vec2 ap = minus(j.P, j.A);
  const Vec2 bc = minus(j.C, j.B);
  const double bc_len = std::hypot(bc.x, bc.y);
  const Vec2 l{bc.x / bc_len, bc.y / bc_len};
  const double lever = cross(ab, l);
  if (std::fabs(lever) < kMinLeverSine * fb.AB_m) {
    return Error{
        "the arc and the link are aligned (the dead point at the shortest reach): "
        "no finite link force holds the arc",
        "tip_m"};
  }
  HubTorques t;
  t.link_tension_n = -cross(ap, force_n) / lever;
  const Vec2 link_on_b{t.link_tension_n * l.x, t.link_tension_n * l.y};
  // Inner hub: the link pulls C with -T l.
  t.inner_nm = -cross(j.C, link_on_b);
  // Outer hub: the pin at A carries what the arc passes on, T l + F.
  t.outer_nm = cross(j.A, Vec2{link_on_b.x + force_n.x, link_on_b.y + force_n.y});
  return t;
}

HubTorques through_planetary(const HubTorques& at_hubs, const Planetary& planetary) {
  if (!planetary.present) return at_hubs;
  // Virtual work: tau_I d(carrier) = tau_I (N_S d(sun) + N_R d(ring)) / (N_S + N_R).
  const double total = planetary.sun_teeth + planetary.ring_teeth;
  HubTorques t = at_hubs;
  t.outer_nm = at_hubs.outer_nm + at_hubs.inner_nm * planetary.ring_teeth / total;
  t.inner_nm = at_hubs.inner_nm * planetary.sun_teeth / total;
  return t;
}

}  // namespace wheg::kin
