// The robot's parts as a viewer draws them when no physics world exists (the real robot):
// robot/part_shapes.hpp's list, with poses from the measured hub angles through the
// four-bar (robot/four_bar.hpp). An arc's part frame is the arc frame (robot/arc_curve.hpp:
// origin A, x along A->P), so every arc has the same shapes. The chassis pose is not
// measured on hardware: it stays at the nominal standing pose (origin, level, wheel centres
// at the commanded height).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>
#include <wheg/core/session.hpp>
#include <wheg/robot/part_shapes.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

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
