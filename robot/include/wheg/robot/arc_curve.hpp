#pragma once
// An arc as a rigid body in its own 2-D frame: origin A, x along A->P, y 90 deg CCW of x
// (wheel-plane frame, robot/four_bar.hpp). The engine's arc bodies, the engine's and the
// hardware's drawn arcs all start from this curve.

#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::kin {

// Segments (capsules) an arc is drawn and simulated with: within 0.9 mm of the true rim.
constexpr int kArcSegments = 3;

// Coordinates of the wheel-plane point `p_m` in the frame of an arc placed at `joints`.
Vec2 arc_local(const ArcJoints& joints, Vec2 p_m);

// The arc's centre line in its own frame: the rim (radius DA about D) from A to P in the
// collapsed pose (offset rolling_offset_rad), cut into `segments` equal angles, so that a
// collapsed wheel is round. segments + 1 points, A first, the last exactly P. Error when the
// linkage does not assemble at the rolling offset.
Expected<std::vector<Vec2>> arc_curve(const FourBar& fb, int segments);

}  // namespace wheg::kin
