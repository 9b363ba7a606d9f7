// The four-bar as circle intersections. Everything is first solved in the outer hub's own
// frame (A on the +x axis, angle gamma = beta - phi_O of the A->P direction), then rotated
// by phi_O. Both ends of the working range have closed forms (see docs/kinematics.md):
//   reach_min: A, B and C collinear (|AC| = AB + CB), the inner hub's dead point, where
//              e(gamma) peaks;
//   reach_max: the first of the toggle D, C, B collinear (|DB| = DC + CB) and the arc
//              pointing straight out (gamma = 2 pi, |DP| = DA + AP).

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>

#include <wheg/robot/four_bar.hpp>

namespace wheg::kin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Rounding slack at the ends of the range: a reach or offset this close outside is taken
// as the end itself (a height at h_max must not fail on the last bit).
constexpr double kReachSlack_m = 1e-12;
constexpr double kOffsetSlack_rad = 1e-9;
// Relative slack on h^2 for circles that touch (the two range ends are tangencies).
constexpr double kTangentSlack = 1e-10;

Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
Vec2 operator*(double s, Vec2 a) {
  return {s * a.x, s * a.y};
}
double norm(Vec2 a) {
  return std::hypot(a.x, a.y);
}
double angle_of(Vec2 a) {
  return std::atan2(a.y, a.x);
}
Vec2 unit_at(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad)};
}
Vec2 rotate(Vec2 a, double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}

// Into (-pi, pi].
double wrap_pi(double a) {
  a = std::remainder(a, kTwoPi);
  return a <= -kPi ? a + kTwoPi : a;
}

// Into [pi/2, 5 pi/2): the working branch has gamma in about [pi, 2 pi], away from both ends.
double wrap_gamma(double g) {
  g = std::fmod(g - 0.5 * kPi, kTwoPi);
  if (g < 0.0) g += kTwoPi;
  return g + 0.5 * kPi;
}

// The intersection of circle (c0, r0) and circle (c1, r1) on the left of c0 -> c1.
std::optional<Vec2> left_intersection(Vec2 c0, double r0, Vec2 c1, double r1) {
  const Vec2 d = c1 - c0;
  const double dist = norm(d);
  if (!(dist > 0.0)) return std::nullopt;
  const double a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist);
  double h2 = r0 * r0 - a * a;
  if (h2 < 0.0) {
    if (h2 < -kTangentSlack * r0 * r0) return std::nullopt;
    h2 = 0.0;
  }
  const double h = std::sqrt(h2);
  const Vec2 ex = (1.0 / dist) * d;
  const Vec2 ey{-ex.y, ex.x};
  return c0 + a * ex + h * ey;
}

// --- In the outer hub's frame: D at the origin, A = (DA, 0). ---

Vec2 a_local(const FourBar& fb) {
  return {fb.DA_m, 0.0};
}
Vec2 p_local(const FourBar& fb, double gamma) {
  return a_local(fb) + fb.AP_m * unit_at(gamma);
}
Vec2 b_local(const FourBar& fb, double gamma) {
  return a_local(fb) + fb.AB_m * unit_at(gamma - fb.alpha_AB_rad);
}
double reach_of_gamma(const FourBar& fb, double gamma) {
  return norm(p_local(fb, gamma));
}
// gamma in [pi, 2 pi] for a reach in [|DA - AP|, DA + AP]: the arc trails the rotation.
double gamma_of_reach(const FourBar& fb, double reach_m) {
  const double c =
      (reach_m * reach_m - fb.DA_m * fb.DA_m - fb.AP_m * fb.AP_m) / (2.0 * fb.DA_m * fb.AP_m);
  return kTwoPi - std::acos(std::fmin(1.0, std::fmax(-1.0, c)));
}
// C for the arc at gamma: the branch keeps C on the left of D -> B.
std::optional<Vec2> c_local_of_gamma(const FourBar& fb, double gamma) {
  return left_intersection({0.0, 0.0}, fb.DC_m, b_local(fb, gamma), fb.CB_m);
}
// The arc angle for an offset: B on the left of A -> C (the same assembly as above).
std::optional<double> gamma_of_offset(const FourBar& fb, double offset_rad) {
  const Vec2 c = fb.DC_m * unit_at(offset_rad);
  const auto b = left_intersection(a_local(fb), fb.AB_m, c, fb.CB_m);
  if (!b) return std::nullopt;
  return wrap_gamma(angle_of(*b - a_local(fb)) + fb.alpha_AB_rad);
}

struct Branch {
  double gamma_lo = kPi;
  double gamma_hi = kTwoPi;
  WorkingRange range{};
};

Branch branch_of(const FourBar& fb) {
  Branch br;
  // Dead point: C on circle (D, DC) and circle (A, AB + CB), left of D -> A.
  if (auto c = left_intersection({0.0, 0.0}, fb.DC_m, a_local(fb), fb.AB_m + fb.CB_m)) {
    br.gamma_lo = wrap_gamma(angle_of(*c - a_local(fb)) + fb.alpha_AB_rad);
  }
  // Toggle: |DB|^2 = DA^2 + AB^2 + 2 DA AB cos(gamma - alpha) = (DC + CB)^2.
  const double reach_db = fb.DC_m + fb.CB_m;
  const double c =
      (reach_db * reach_db - fb.DA_m * fb.DA_m - fb.AB_m * fb.AB_m) / (2.0 * fb.DA_m * fb.AB_m);
  if (c <= 1.0 && c >= -1.0) {
    const double s = std::acos(c);
    for (double g : {fb.alpha_AB_rad - s, fb.alpha_AB_rad + s}) {
      // The first crossing after the dead point.
      double t = std::fmod(g - br.gamma_lo, kTwoPi);
      if (t <= 0.0) t += kTwoPi;
      br.gamma_hi = std::fmin(br.gamma_hi, br.gamma_lo + t);
    }
  }
  br.range.reach_min_m = reach_of_gamma(fb, br.gamma_lo);
  br.range.reach_max_m = reach_of_gamma(fb, br.gamma_hi);
  const auto c_lo = c_local_of_gamma(fb, br.gamma_lo);
  const auto c_hi = c_local_of_gamma(fb, br.gamma_hi);
  br.range.offset_at_reach_min_rad = c_lo ? angle_of(*c_lo) : std::nan("");
  br.range.offset_at_reach_max_rad = c_hi ? angle_of(*c_hi) : std::nan("");
  return br;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

Error reach_error(const WorkingRange& r, double reach_m, const char* field) {
  return Error{"reach " + num(reach_m) + " m is outside the working range [" + num(r.reach_min_m) +
                   ", " + num(r.reach_max_m) + "] m",
               field};
}

// Offset in the outer frame for a reach already checked against the range.
Expected<double> offset_in_range(const FourBar& fb, const Branch& br, double reach_m,
                                 const char* field) {
  const auto& r = br.range;
  if (!(reach_m >= r.reach_min_m - kReachSlack_m && reach_m <= r.reach_max_m + kReachSlack_m)) {
    return reach_error(r, reach_m, field);
  }
  double gamma = gamma_of_reach(fb, reach_m);
  gamma = std::fmin(br.gamma_hi, std::fmax(br.gamma_lo, gamma));
  const auto c = c_local_of_gamma(fb, gamma);
  if (!c) return Error{"the linkage does not assemble at reach " + num(reach_m) + " m", field};
  return angle_of(*c);
}

}  // namespace

WorkingRange working_range(const FourBar& fb) {
  return branch_of(fb).range;
}

Status validate_four_bar(const FourBar& fb) {
  const Branch br = branch_of(fb);
  const auto& r = br.range;
  const double folded = std::fabs(fb.DA_m - fb.AP_m);
  if (!(std::isfinite(r.offset_at_reach_min_rad) && std::isfinite(r.offset_at_reach_max_rad)) ||
      !(r.reach_max_m > r.reach_min_m) || !(r.reach_min_m > folded)) {
    return Error{"the linkage has no working range on the chosen branch", "four_bar"};
  }
  constexpr int kSamples = 2000;
  double previous = 0.0;
  for (int i = 0; i <= kSamples; ++i) {
    const double g = br.gamma_lo + (br.gamma_hi - br.gamma_lo) * i / kSamples;
    const auto c = c_local_of_gamma(fb, g);
    if (!c) return Error{"the linkage does not assemble inside its working range", "four_bar"};
    const double e = angle_of(*c);
    if (i > 0 && !(e < previous)) {
      return Error{"the hub offset is not monotonic over the working range", "four_bar"};
    }
    const auto back = gamma_of_offset(fb, e);
    if (!back || std::fabs(*back - g) > 1e-6) {
      return Error{"forward and inverse kinematics disagree on the branch", "four_bar"};
    }
    previous = e;
  }
  return Status::success();
}

Expected<ArcJoints> arc_fk(const FourBar& fb, const HubAngles& hubs) {
  const Branch br = branch_of(fb);
  const auto& r = br.range;
  double e = wrap_pi(hubs.inner_rad - hubs.outer_rad);
  const double e_lo = r.offset_at_reach_max_rad;
  const double e_hi = r.offset_at_reach_min_rad;
  if (!(e >= e_lo - kOffsetSlack_rad && e <= e_hi + kOffsetSlack_rad)) {
    return Error{"hub offset " + num(e) + " rad is outside the working range [" + num(e_lo) + ", " +
                     num(e_hi) + "] rad",
                 "offset_rad"};
  }
  e = std::fmin(e_hi, std::fmax(e_lo, e));
  const auto gamma = gamma_of_offset(fb, e);
  if (!gamma) return Error{"the linkage does not assemble at offset " + num(e), "offset_rad"};
  const double g = std::fmin(br.gamma_hi, std::fmax(br.gamma_lo, *gamma));
  const double phi_o = hubs.outer_rad;
  ArcJoints j;
  j.A = rotate(a_local(fb), phi_o);
  j.B = rotate(b_local(fb, g), phi_o);
  j.C = rotate(fb.DC_m * unit_at(e), phi_o);
  j.P = rotate(p_local(fb, g), phi_o);
  return j;
}

Expected<ArcJoints> arc_fk(const FourBar& fb, int n_arcs, int k, const HubAngles& hubs) {
  if (n_arcs < 1 || k < 0 || k >= n_arcs) {
    return Error{
        "arc index " + std::to_string(k) + " is not in [0, " + std::to_string(n_arcs - 1) + "]",
        "arc"};
  }
  const double shift = kTwoPi * k / n_arcs;
  return arc_fk(fb, HubAngles{hubs.outer_rad + shift, hubs.inner_rad + shift});
}

Expected<HubAngles> arc_ik(const FourBar& fb, Vec2 tip_m) {
  const Branch br = branch_of(fb);
  const double reach = norm(tip_m);
  auto e = offset_in_range(fb, br, reach, "tip_m");
  if (!e) return e.error();
  const double gamma = std::fmin(br.gamma_hi, std::fmax(br.gamma_lo, gamma_of_reach(fb, reach)));
  const double phi_o = wrap_pi(angle_of(tip_m) - angle_of(p_local(fb, gamma)));
  return HubAngles{phi_o, phi_o + *e};
}

Expected<double> reach_for_offset(const FourBar& fb, double offset_rad) {
  auto j = arc_fk(fb, HubAngles{0.0, offset_rad});
  if (!j) return j.error();
  return norm(j->P);
}

Expected<double> offset_for_reach(const FourBar& fb, double reach_m) {
  return offset_in_range(fb, branch_of(fb), reach_m, "reach_m");
}

double rolling_offset_rad(const FourBar& fb) {
  const Branch br = branch_of(fb);
  const double reach = std::fmin(br.range.reach_max_m, std::fmax(br.range.reach_min_m, fb.DA_m));
  auto e = offset_in_range(fb, br, reach, "reach_m");
  return e ? *e : br.range.offset_at_reach_min_rad;
}

}  // namespace wheg::kin
