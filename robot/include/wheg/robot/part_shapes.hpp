#pragma once
// The robot's moving parts as a viewer draws them (the "parts" of Session::scene_json):
// names, kinds and shapes in part frames, in the order of Snapshot::parts. One list for the
// simulated and the real robot, so that the page draws both the same way.
//
// The chassis and the hubs are the same for every backend. An arc's shapes are given in the
// frame its poses use, which is the backend's to choose: the engine's arc bodies sit at
// their centre of mass, the hardware puts the arc frame at the arc's hinge A.

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/robot/robot_description.hpp>

namespace wheg {

enum class PartKind { chassis, outer_hub, inner_hub, arc };
std::string_view to_string(PartKind kind);

enum class PartShapeKind { box, cylinder, capsule };
std::string_view to_string(PartShapeKind kind);

// One shape in its part's frame. Cylinders and capsules lie along local z and `length_m` is
// the straight part (a capsule adds a half-sphere of `radius_m` at each end).
struct PartShape {
  PartShapeKind kind = PartShapeKind::box;
  std::array<double, 3> p_m{0.0, 0.0, 0.0};
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};  // unit quaternion w, x, y, z
  std::array<double, 3> size_m{0.0, 0.0, 0.0};  // box: full extents along local x, y, z
  double radius_m = 0.0;                        // cylinder, capsule
  double length_m = 0.0;                        // cylinder, capsule
  bool operator==(const PartShape&) const = default;
};

struct RobotPart {
  std::string name;  // "chassis", "wheel2.outer_hub", "wheel2.inner_hub", "wheel2.arc4"
  PartKind kind = PartKind::chassis;
  int wheel = -1;  // -1 for the chassis
  int arc = -1;    // -1 but for arcs
  std::vector<PartShape> shapes;
  bool operator==(const RobotPart&) const = default;
};

// Capsules of `radius_m` along the polyline `points_m`, one a segment, each centred on its
// segment's midpoint less `origin_m`, +z along the segment.
std::vector<PartShape> capsule_chain(const std::vector<std::array<double, 3>>& points_m,
                                     const std::array<double, 3>& origin_m, double radius_m);

// The shapes of arc `arc` of wheel `wheel` in the frame of its part poses.
using ArcShapes = std::function<std::vector<PartShape>(std::size_t wheel, int arc)>;

// Chassis first (its box), then per wheel: outer hub and inner hub (thin discs of radius
// DA and DC about the axle, drawn only: hubs do not collide), arcs 0..n-1 (`arc_shapes`).
std::vector<RobotPart> robot_parts(const RobotDescription& robot, const ArcShapes& arc_shapes);

// Where a wheel's outer hub (inner hub: + 1) stands in that list.
std::size_t outer_hub_part_index(const RobotDescription& robot, std::size_t wheel);

}  // namespace wheg
