#pragma once
// Section II / III: the hub offset that keeps the wheel centre at height h while the tip
// in contact crosses the stance (tip angle within +/- pi/N of straight down), giving the
// X and R that the CPGs need.

#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/robot/four_bar.hpp>

namespace wheg::kin {

struct HeightRange {
  double min_m = 0.0;
  double max_m = 0.0;
};

// Heights for which the whole stance stays in the working range: the tip straight below
// needs reach h - r_tip >= reach_min, the stance ends need (h - r_tip) / cos(pi/N) <= reach_max.
HeightRange height_range(const FourBar& fb, int n_arcs);

struct HeightExtension {
  double height_m = 0.0;
  double stance_half_angle_rad = 0.0;        // pi / N
  double offset_at_max_extension_rad = 0.0;  // X: tip at a stance end
  double offset_below_rad = 0.0;             // tip straight below the centre
  double amplitude_rad = 0.0;                // R = X - offset_below
};

// No allocation: controllers call it inside update() when h changes.
// Error (naming the valid height range) when h is outside height_range().
Expected<HeightExtension> extension_for_height(const FourBar& fb, int n_arcs, double h_m);

struct OffsetSample {
  double tip_angle_rad = 0.0;  // from straight down, positive as the wheel rolls forward
  Vec2 tip_m{};                // on the line y = -(h - r_tip)
  HubAngles hubs{};
};

// The U-shaped offset trajectory of Fig. 3(d), `count` >= 2 samples across the stance.
Expected<std::vector<OffsetSample>> offset_trajectory(const FourBar& fb, int n_arcs, double h_m,
                                                      int count);

}  // namespace wheg::kin
