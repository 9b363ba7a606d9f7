#pragma once
// The robot's parts as a viewer draws them when no physics world exists (the real robot):
// the chassis box, the two hubs and the n arcs of each wheel, with shapes in part frames and
// poses from the measured hub angles through the four-bar (robot/four_bar.hpp). The chassis
// pose is not measured on hardware: it stays at the nominal standing pose (origin, level,
// wheel centres at the commanded height). The shapes, names and order match the engine's
// scene document (Session::scene_json), so the page draws both the same way.

#include <array>
#include <string>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>
#include <wheg/core/session.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

struct PartShape {
  std::string shape;  // "box", "cylinder", "capsule"; cylinders and capsules along local z
  std::array<double, 3> p_m{0.0, 0.0, 0.0};
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> size_m{0.0, 0.0, 0.0};  // box
  double radius_m = 0.0;                        // cylinder, capsule
  double length_m = 0.0;                        // cylinder, capsule
};

struct RobotPart {
  std::string name;  // "chassis", "wheel2.outer_hub", "wheel2.inner_hub", "wheel2.arc4"
  std::string kind;  // "chassis", "outer_hub", "inner_hub", "arc"
  int wheel = -1;
  int arc = -1;
  std::vector<PartShape> shapes;
};

class RobotParts {
 public:
  // Error (naming the wheel) when a wheel's four-bar does not assemble.
  static Expected<RobotParts> build(const RobotDescription& robot);

  // Chassis first, then per wheel: outer hub, inner hub, arcs 0..n-1.
  const std::vector<RobotPart>& parts() const { return parts_; }

  // World poses of every part for these hub angles, the chassis standing with its wheel
  // centres `height_m` above flat ground. An arc whose hub offset lies outside the
  // four-bar's working range (a hub turned by hand while idle) keeps its entry in `out`
  // (pass the previous poses to keep them still). `out` is resized to parts().size().
  void poses(const std::array<HubState, kHubCount>& hubs, double height_m,
             std::vector<PartPose>& out) const;

 private:
  RobotDescription robot_;
  std::vector<RobotPart> parts_;
};

// The scene document of Session::scene_json for the real robot: flat ground, no obstacles,
// these parts. `name` goes into "name", fidelity is "hardware".
std::string hardware_scene_json(const RobotParts& parts, const std::string& name,
                                std::uint64_t revision);

}  // namespace wheg::hardware
