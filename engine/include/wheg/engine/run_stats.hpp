#pragma once
// Summary metrics of a run from the 100 Hz pose samples (the paper's Table III measures):
// wheel-centre height above the ground under the chassis, forward speed, heading drift.

#include <cstddef>
#include <vector>

#include <wheg/engine/geometry.hpp>
#include <wheg/engine/sensors.hpp>

namespace wheg::engine {

struct RunStats {
  std::size_t samples = 0;
  double duration_s = 0.0;
  double height_mean_m = 0.0;  // wheel-centre plane above the ground under the chassis
  double height_sd_m = 0.0;
  double speed_mean_m_s = 0.0;  // distance along the start heading / time
  double lateral_m = 0.0;       // final sideways displacement from the start heading
  Pose final_pose{};
};

// Over the samples with t >= from_s. wheel_centre_above_com_m lifts the chassis position to
// the wheel-centre plane.
RunStats run_stats(const std::vector<PoseSample>& samples, const StaticGeometry& ground,
                   double wheel_centre_above_com_m, double from_s);

}  // namespace wheg::engine
