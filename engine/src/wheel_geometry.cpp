#include "wheel_geometry.hpp"

#include <algorithm>
#include <cmath>

#include <wheg/robot/arc_curve.hpp>

namespace wheg::engine::detail {
namespace {

kin::Vec2 sub(kin::Vec2 a, kin::Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
// sqrt rather than std::hypot: hypot's overflow care costs 5x and these are millimetres.
double norm(kin::Vec2 a) {
  return std::sqrt(a.x * a.x + a.y * a.y);
}

}  // namespace

double Frame2::angle_rad() const {
  return std::atan2(ex.y, ex.x);
}

Frame2 arc_frame(const kin::ArcJoints& joints) {
  const kin::Vec2 d = sub(joints.P, joints.A);
  const double len = norm(d);
  Frame2 f;
  f.origin = joints.A;
  f.ex = {d.x / len, d.y / len};
  f.ey = {-f.ex.y, f.ex.x};
  return f;
}

Expected<ArcTemplate> make_arc_template(const FourBar& fb, double arc_mass_kg, int segments) {
  auto joints = kin::arc_fk(fb, kin::HubAngles{0.0, kin::rolling_offset_rad(fb)});
  if (!joints) return joints.error();
  auto curve = kin::arc_curve(fb, segments);
  if (!curve) return curve.error();
  ArcTemplate t;
  t.radius_m = fb.tip_radius_m;
  t.mass_kg = arc_mass_kg;
  t.b_local = kin::arc_local(*joints, joints->B);
  t.curve = std::move(curve).value();
  // Mass along the chain in proportion to segment length.
  double total = 0.0;
  kin::Vec2 moment{0.0, 0.0};
  for (std::size_t i = 1; i < t.curve.size(); ++i) {
    const double len = norm(sub(t.curve[i], t.curve[i - 1]));
    total += len;
    moment.x += len * 0.5 * (t.curve[i].x + t.curve[i - 1].x);
    moment.y += len * 0.5 * (t.curve[i].y + t.curve[i - 1].y);
  }
  t.com_local = {moment.x / total, moment.y / total};
  return t;
}

Expected<ArcTable> ArcTable::build(const FourBar& fb, double e_lo_rad, double e_hi_rad) {
  constexpr int kSamples = 4096;
  ArcTable t;
  t.e_lo_ = e_lo_rad;
  t.step_ = (e_hi_rad - e_lo_rad) / (kSamples - 1);
  t.samples_.reserve(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    auto j = kin::arc_fk(fb, kin::HubAngles{0.0, e_lo_rad + t.step_ * i});
    if (!j) return j.error();
    t.samples_.push_back(*j);
  }
  return t;
}

kin::ArcJoints ArcTable::at(double e_rad) const {
  const double f =
      std::clamp((e_rad - e_lo_) / step_, 0.0, static_cast<double>(samples_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(f), samples_.size() - 2);
  const double u = f - static_cast<double>(i);
  const kin::ArcJoints& a = samples_[i];
  const kin::ArcJoints& b = samples_[i + 1];
  auto mix = [u](kin::Vec2 p, kin::Vec2 q) {
    return kin::Vec2{p.x + u * (q.x - p.x), p.y + u * (q.y - p.y)};
  };
  return {mix(a.A, b.A), mix(a.B, b.B), mix(a.C, b.C), mix(a.P, b.P)};
}

Expected<double> wheel_lowest_m(const FourBar& fb, int n_arcs, const ArcTemplate& arc,
                                const kin::HubAngles& hubs) {
  double lowest = 1e9;
  for (int k = 0; k < n_arcs; ++k) {
    auto j = kin::arc_fk(fb, n_arcs, k, hubs);
    if (!j) return j.error();
    const Frame2 f = arc_frame(*j);
    for (const auto& c : arc.curve) lowest = std::fmin(lowest, f.apply(c).y - arc.radius_m);
  }
  return lowest;
}

double inner_hub_torque(const kin::ArcJoints& j, kin::Vec2 point_m, kin::Vec2 force_n) {
  const kin::Vec2 ab = sub(j.B, j.A);
  const kin::Vec2 bc = sub(j.C, j.B);
  const double len = norm(bc);
  if (!(len > 0.0)) return 0.0;
  const kin::Vec2 l{bc.x / len, bc.y / len};  // tension pulls B towards C
  const double lever = cross2(ab, l);
  if (std::fabs(lever) < 1e-9) return 0.0;  // toggle: the link carries no moment
  const double tension = -cross2(sub(point_m, j.A), force_n) / lever;
  // The link pulls C towards B with the tension.
  const kin::Vec2 f_c{-tension * l.x, -tension * l.y};
  return cross2(j.C, f_c);
}

}  // namespace wheg::engine::detail
