#pragma once
// Section II / III: the hub offset that keeps the wheel centre at height h while the tip
// in contact crosses the stance (tip angle within +/- pi/N of straight down), giving the
// X and R that the CPGs need.

#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {

struct HeightRange {
  double min_m = 0.0;
  double max_m = 0.0;
};

// Heights for which the whole stance stays in the working range: the tip straight below
// needs reach h - r_tip >= reach_min, the stance ends need (h - r_tip) / cos(pi/N) <= reach_max.
// Table V, N = 5: [0.045233, 0.110966] m. Empty (min > max) for N < 3.
HeightRange height_range(const FourBar& fb, int n_arcs);
// The heights every wheel of the robot reaches (the intersection of their ranges).
HeightRange height_range(const RobotDescription& robot);

struct HeightExtension {
  double height_m = 0.0;
  double stance_half_angle_rad = 0.0;        // pi / N
  double offset_at_max_extension_rad = 0.0;  // X: tip at a stance end
  double offset_below_rad = 0.0;             // tip straight below the centre
  double amplitude_rad = 0.0;                // R = X - offset_below
};

// Sign of R: the offset e = phi_I - phi_O FALLS as the tip moves out (see four_bar.hpp), so
// X < offset_below and R < 0 (Table V, h = 0.10 m: X = 0.5480, offset_below = 0.8675,
// R = -0.3195 rad). Over a stance the offset runs from X up to offset_below (tip straight
// below) and back down to X: X + |R| at minimum extension, X at maximum extension.
// No allocation, closed form (well under a microsecond): controllers call it inside update()
// when h changes. Error (naming the valid height range) when h is outside height_range() or
// N < 3.
Expected<HeightExtension> extension_for_height(const FourBar& fb, int n_arcs, double h_m);

struct OffsetSample {
  double tip_angle_rad = 0.0;  // from straight down, positive as the wheel rolls forward
  Vec2 tip_m{};                // on the line y = -(h - r_tip)
  HubAngles hubs{};
};

// The offset trajectory of Fig. 3(d), `count` >= 2 samples evenly spaced in tip angle from
// -pi/N to +pi/N (both ends included). With e = phi_I - phi_O its U opens downwards: the
// maximum is offset_below at tip angle 0, the ends are X. Allocates (not for update()).
Expected<std::vector<OffsetSample>> offset_trajectory(const FourBar& fb, int n_arcs, double h_m,
                                                      int count);

}  // namespace wheg::kin
