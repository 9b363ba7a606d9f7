#pragma once
// The figures of the authors' logged Webots runs (docs/authors.md), computed from wheg's
// pose trace exactly as scripts/authors_logs.py computes them from the logs: a steady
// turn's yaw rate, path speed and radius over a window, and a block climb's start,
// all-wheels-on-top time, duration, peak nose-up, speed and wheel-centre height on the top.
// Pure functions of the pose trace (world frame, z up) and the wheel-centre positions in the
// chassis frame: no world, no files. Undefined figures are NaN.

#include <array>
#include <limits>
#include <optional>
#include <vector>

#include <wheg/engine/geometry.hpp>
#include <wheg/engine/sensors.hpp>

namespace wheg::engine {

// The samples with from_s <= t <= to_s (to_s unset: the end of the trace).
struct TurnWindow {
  double from_s = 4.0;
  std::optional<double> to_s;
  double chord_s = 0.25;  // path length: chords between samples this far apart
  bool operator==(const TurnWindow&) const = default;
};

struct TurnMetrics {
  double yaw_rate_rad_s = std::numeric_limits<double>::quiet_NaN();  // LSQ slope, unwrapped
  double path_speed_m_s = std::numeric_limits<double>::quiet_NaN();  // chord length / time
  double radius_m = std::numeric_limits<double>::quiet_NaN();        // speed / |yaw rate|
};

TurnMetrics turn_metrics(const std::vector<PoseSample>& poses, const TurnWindow& window);

// A block the robot climbs along world +x: near face, top and far face, and the thresholds
// of the script (its defaults).
struct ClimbBlock {
  double face_x_m = 0.5;
  double top_z_m = 0.12;
  double far_face_x_m = 1.2;
  double start_nose_up_rad = 0.1;  // climb start: first sample with nose-up >= this
  double clearance_m = 0.065;      // on top: every wheel centre this far above the top
  double hold_s = 0.5;             // ... past the face, for this long
  std::optional<double> until_s;   // the on-top window ends here at the latest (a new command)
  bool operator==(const ClimbBlock&) const = default;
};

struct ClimbMetrics {
  double start_s = std::numeric_limits<double>::quiet_NaN();
  double on_top_s = std::numeric_limits<double>::quiet_NaN();
  double duration_s = std::numeric_limits<double>::quiet_NaN();  // on_top_s - start_s
  // Largest nose-up from the trace's start to the end of the on-top window (the whole trace
  // when the robot never got on top).
  double max_nose_up_rad = std::numeric_limits<double>::quiet_NaN();
  double speed_on_top_m_s = std::numeric_limits<double>::quiet_NaN();          // LSQ slope of x
  double wheel_height_above_top_m = std::numeric_limits<double>::quiet_NaN();  // mean
};

using WheelCentres = std::array<Vec3, 4>;  // in the chassis frame, m

ClimbMetrics climb_metrics(const std::vector<PoseSample>& poses,
                           const WheelCentres& wheel_centres_body_m, const ClimbBlock& block);

// Nose-up angle: the elevation of the chassis' x axis, asin(R_zx); the logs' -pitch of an
// extrinsic x-y-z decomposition.
double nose_up_rad(const Quat& q_world_body);

}  // namespace wheg::engine
