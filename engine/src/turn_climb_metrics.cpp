// Mirrors scripts/authors_logs.py (analyse_turn, analyse_climb) step by step, so that a
// wheg trial and an authors' log give comparable figures; keep the two in step.

#include <algorithm>
#include <cmath>
#include <numbers>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/turn_climb_metrics.hpp>

namespace wheg::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps_s = 1e-9;  // the script's tolerance on window edges

// Least-squares slope of v over t (NaN for fewer than two distinct times).
double slope(const std::vector<double>& t, const std::vector<double>& v) {
  const auto n = static_cast<double>(t.size());
  if (t.size() < 2) return kNaN;
  double mt = 0.0;
  double mv = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    mt += t[i];
    mv += v[i];
  }
  mt /= n;
  mv /= n;
  double stt = 0.0;
  double stv = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    stt += (t[i] - mt) * (t[i] - mt);
    stv += (t[i] - mt) * (v[i] - mv);
  }
  return stt > 0.0 ? stv / stt : kNaN;
}

double x_of(const PoseSample& p) {
  return p.pose.p_world_body_m[0];
}
double y_of(const PoseSample& p) {
  return p.pose.p_world_body_m[1];
}

// Sum of the (x, y) chords between samples about chord_s apart (and the last), over the
// window's duration.
double chord_speed(const std::vector<const PoseSample*>& w, double chord_s) {
  std::vector<const PoseSample*> picked{w.front()};
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i]->t_s - picked.back()->t_s >= chord_s - kEps_s) picked.push_back(w[i]);
  }
  if (picked.back() != w.back()) picked.push_back(w.back());
  double length_m = 0.0;
  for (std::size_t i = 1; i < picked.size(); ++i) {
    length_m += std::hypot(x_of(*picked[i]) - x_of(*picked[i - 1]),
                           y_of(*picked[i]) - y_of(*picked[i - 1]));
  }
  const double duration_s = w.back()->t_s - w.front()->t_s;
  return duration_s > 0.0 ? length_m / duration_s : kNaN;
}

std::vector<double> unwrapped_yaw(const std::vector<const PoseSample*>& w) {
  std::vector<double> out;
  out.reserve(w.size());
  for (const PoseSample* p : w) {
    const double yaw = math::yaw_rad(p->pose.q_world_body);
    if (out.empty()) {
      out.push_back(yaw);
      continue;
    }
    double d = yaw - out.back();
    d -= 2.0 * std::numbers::pi * std::round(d / (2.0 * std::numbers::pi));
    out.push_back(out.back() + d);
  }
  return out;
}

using Centres = std::array<Vec3, 4>;

Centres world_centres(const PoseSample& p, const WheelCentres& body) {
  Centres out{};
  for (std::size_t w = 0; w < body.size(); ++w) {
    const Vec3 r = math::rotate(p.pose.q_world_body, body[w]);
    for (std::size_t k = 0; k < 3; ++k) out[w][k] = p.pose.p_world_body_m[k] + r[k];
  }
  return out;
}

bool on_top(const Centres& c, const ClimbBlock& b) {
  return std::all_of(c.begin(), c.end(), [&](const Vec3& w) {
    return w[0] > b.face_x_m && w[2] >= b.top_z_m + b.clearance_m;
  });
}

double front_x(const Centres& c) {
  return std::max_element(c.begin(), c.end(),
                          [](const Vec3& a, const Vec3& b) { return a[0] < b[0]; })
      ->at(0);
}

// The first sample from `start` on from which the on-top condition holds for hold_s
// (the script's search, including its skipping past a run that was too short).
std::optional<std::size_t> first_on_top(const std::vector<PoseSample>& poses,
                                        const std::vector<Centres>& centres, std::size_t start,
                                        const ClimbBlock& b) {
  const std::size_t n = poses.size();
  std::size_t i = start;
  while (i < n) {
    if (!on_top(centres[i], b)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && poses[j].t_s - poses[i].t_s < b.hold_s - kEps_s && on_top(centres[j], b)) ++j;
    if (j < n && poses[j].t_s - poses[i].t_s >= b.hold_s - kEps_s) return i;
    i = j + 1;
  }
  return std::nullopt;
}

// The last sample of the on-top window that starts at `top`.
std::size_t on_top_end(const std::vector<PoseSample>& poses, const std::vector<Centres>& centres,
                       std::size_t top, const ClimbBlock& b) {
  std::size_t end = top;
  while (end + 1 < poses.size()) {
    const std::size_t k = end + 1;
    if (b.until_s && poses[k].t_s > *b.until_s) break;
    if (front_x(centres[k]) >= b.far_face_x_m) break;
    if (!on_top(centres[k], b)) break;
    end = k;
  }
  return end;
}

}  // namespace

double nose_up_rad(const Quat& q) {
  // R_zx = 2 (x z - w y): the z component of the chassis' x axis.
  const double s = 2.0 * (q[1] * q[3] - q[0] * q[2]);
  return std::asin(std::clamp(s, -1.0, 1.0));
}

TurnMetrics turn_metrics(const std::vector<PoseSample>& poses, const TurnWindow& window) {
  TurnMetrics m;
  std::vector<const PoseSample*> w;
  for (const auto& p : poses) {
    if (p.t_s >= window.from_s - kEps_s && (!window.to_s || p.t_s <= *window.to_s + kEps_s)) {
      w.push_back(&p);
    }
  }
  if (w.size() < 2) return m;
  std::vector<double> t;
  t.reserve(w.size());
  for (const PoseSample* p : w) t.push_back(p->t_s);
  m.yaw_rate_rad_s = slope(t, unwrapped_yaw(w));
  m.path_speed_m_s = chord_speed(w, window.chord_s);
  if (std::isfinite(m.yaw_rate_rad_s) && m.yaw_rate_rad_s != 0.0) {
    m.radius_m = m.path_speed_m_s / std::fabs(m.yaw_rate_rad_s);
  }
  return m;
}

ClimbMetrics climb_metrics(const std::vector<PoseSample>& poses,
                           const WheelCentres& wheel_centres_body_m, const ClimbBlock& block) {
  ClimbMetrics m;
  if (poses.empty()) return m;
  std::vector<Centres> centres;
  centres.reserve(poses.size());
  for (const auto& p : poses) centres.push_back(world_centres(p, wheel_centres_body_m));

  std::optional<std::size_t> start;
  for (std::size_t i = 0; i < poses.size() && !start; ++i) {
    if (nose_up_rad(poses[i].pose.q_world_body) >= block.start_nose_up_rad) start = i;
  }
  std::optional<std::size_t> top;
  if (start) {
    m.start_s = poses[*start].t_s;
    top = first_on_top(poses, centres, *start, block);
  }
  std::size_t upto = poses.size() - 1;
  if (top) {
    m.on_top_s = poses[*top].t_s;
    m.duration_s = m.on_top_s - m.start_s;
    upto = on_top_end(poses, centres, *top, block);
  }
  m.max_nose_up_rad = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i <= upto; ++i) {
    m.max_nose_up_rad = std::max(m.max_nose_up_rad, nose_up_rad(poses[i].pose.q_world_body));
  }
  if (top && upto > *top) {
    std::vector<double> t;
    std::vector<double> x;
    double height_sum_m = 0.0;
    for (std::size_t i = *top; i <= upto; ++i) {
      t.push_back(poses[i].t_s);
      x.push_back(x_of(poses[i]));
      double z = 0.0;
      for (const Vec3& c : centres[i]) z += c[2];
      height_sum_m += z / static_cast<double>(centres[i].size()) - block.top_z_m;
    }
    m.speed_on_top_m_s = slope(t, x);
    m.wheel_height_above_top_m = height_sum_m / static_cast<double>(t.size());
  }
  return m;
}

}  // namespace wheg::engine
