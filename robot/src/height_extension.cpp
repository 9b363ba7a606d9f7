#include <algorithm>
// The stance of one tip at constant wheel-centre height: the tip centre runs along the line
// y = -(h - r_tip) while its direction from D sweeps +/- pi/N about straight down.

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <wheg/robot/height_extension.hpp>

namespace wheg::kin {
namespace {

// Heights this close outside the range are taken as its end (h_max must not fail on the
// last bit).
constexpr double kHeightSlack_m = 1e-12;

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

Status check_arcs(int n_arcs) {
  if (n_arcs < 3) {
    return Error{
        "needs at least 3 arcs for a stance of +/- pi/N (got " + std::to_string(n_arcs) + ")",
        "n_arcs"};
  }
  return Status::success();
}

HeightRange range_from(const FourBar& fb, const WorkingRange& w, int n_arcs) {
  return {w.reach_min_m + fb.tip_radius_m,
          w.reach_max_m * std::cos(std::numbers::pi / n_arcs) + fb.tip_radius_m};
}

Status check_height(const HeightRange& range, double h_m, int n_arcs) {
  if (!(h_m >= range.min_m - kHeightSlack_m && h_m <= range.max_m + kHeightSlack_m)) {
    return Error{"height " + num(h_m) + " m is outside the range [" + num(range.min_m) + ", " +
                     num(range.max_m) + "] m for " + std::to_string(n_arcs) + " arcs",
                 "height_m"};
  }
  return Status::success();
}

}  // namespace

HeightRange height_range(const FourBar& fb, int n_arcs) {
  if (n_arcs < 3) return {fb.tip_radius_m, fb.tip_radius_m - 1.0};  // empty
  return range_from(fb, working_range(fb), n_arcs);
}

Expected<HeightExtension> extension_for_height(const FourBar& fb, int n_arcs, double h_m) {
  if (auto s = check_arcs(n_arcs); !s) return s.error();
  const WorkingRange w = working_range(fb);
  if (auto s = check_height(range_from(fb, w, n_arcs), h_m, n_arcs); !s) return s.error();
  const double half = std::numbers::pi / n_arcs;
  // Clamping keeps the ends of the height range inside the reach range despite rounding.
  const double below_m = std::fmin(w.reach_max_m, std::fmax(w.reach_min_m, h_m - fb.tip_radius_m));
  const double end_m = std::fmin(w.reach_max_m, below_m / std::cos(half));
  auto e_below = offset_for_reach(fb, below_m);
  if (!e_below) return e_below.error();
  auto e_end = offset_for_reach(fb, end_m);
  if (!e_end) return e_end.error();
  HeightExtension x;
  x.height_m = h_m;
  x.stance_half_angle_rad = half;
  x.offset_at_max_extension_rad = *e_end;
  x.offset_below_rad = *e_below;
  x.amplitude_rad = *e_end - *e_below;
  return x;
}

Expected<std::vector<OffsetSample>> offset_trajectory(const FourBar& fb, int n_arcs, double h_m,
                                                      int count) {
  if (auto s = check_arcs(n_arcs); !s) return s.error();
  if (count < 2) {
    return Error{"needs at least 2 samples (got " + std::to_string(count) + ")", "count"};
  }
  const WorkingRange w = working_range(fb);
  if (auto s = check_height(range_from(fb, w, n_arcs), h_m, n_arcs); !s) return s.error();
  const double half = std::numbers::pi / n_arcs;
  const double below_m = std::fmin(w.reach_max_m, std::fmax(w.reach_min_m, h_m - fb.tip_radius_m));
  std::vector<OffsetSample> samples;
  samples.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    OffsetSample s;
    s.tip_angle_rad = -half + 2.0 * half * i / (count - 1);
    // Tip direction (sin t, -cos t): x > 0 (rearward) once the wheel has rolled forward.
    s.tip_m = {below_m * std::tan(s.tip_angle_rad), -below_m};
    auto hubs = arc_ik(fb, s.tip_m);
    if (!hubs) return hubs.error();
    s.hubs = *hubs;
    samples.push_back(s);
  }
  return samples;
}

HeightRange height_range(const RobotDescription& robot) {
  HeightRange common{0.0, 1e9};
  for (const auto& w : robot.wheels) {
    const HeightRange r = height_range(w.four_bar, w.n_arcs);
    common.min_m = std::max(common.min_m, r.min_m);
    common.max_m = std::min(common.max_m, r.max_m);
  }
  return common;
}

}  // namespace wheg::kin
