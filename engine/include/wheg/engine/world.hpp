#pragma once
// The ODE world of one robot in one scene. One World belongs to one thread at a time; any
// number of Worlds may run in parallel threads (each has its own ODE threading context).
// The same robot, scene and options give bit-identical results.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>
#include <wheg/engine/drivetrain.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/geometry.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sensors.hpp>
#include <wheg/robot/part_shapes.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

struct WorldOptions {
  Fidelity fidelity = Fidelity::articulated;
  // The run's seed, for the drivers that reset a controller with it. The world itself draws
  // no random numbers: dWorldStep uses none of ODE's (only dWorldQuickStep would).
  std::uint64_t seed = 0;
  std::optional<RobotStart> start;  // overrides the scene's start
  bool profile = false;             // time collision and solver separately (steady clock)
};

// Wall time spent inside ODE (only with WorldOptions::profile).
struct StepProfile {
  std::uint64_t steps = 0;
  double collide_s = 0.0;        // space collision and contact joints
  double solve_s = 0.0;          // dWorldStep
  double model_s = 0.0;          // the fidelity's own physics around them (reduced: arc placement)
  double total_s = 0.0;          // the whole of World::step
  std::uint64_t contacts = 0;    // contact joints made, summed over the steps
  std::uint64_t duplicates = 0;  // near-duplicate contacts dropped, summed
};

class World {
 public:
  static Expected<std::unique_ptr<World>> create(const RobotDescription& robot, const Scene& scene,
                                                 const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  Fidelity fidelity() const;
  const RobotDescription& robot() const;
  const Scene& scene() const;
  const Drivetrain& drivetrain() const;
  double time_s() const;
  double step_s() const;

  // Motor-side torques [N m] in hub order, applied from the next step on (held). Not
  // limited here: the actuator model limits them.
  void set_motor_torques(const std::array<double, kHubCount>& torque_nm);
  // An external force on the chassis centre of mass for the next step only (pushes, tests).
  void add_chassis_force(const Vec3& f_world_n);

  // One physics step: collide, solve, check. A non-finite or exploding state fails with
  // an error naming the time and the body; the world is then unusable.
  Status step();

  // Hub angles relative to the chassis (unwrapped) and rates, hub order.
  const std::array<HubState, kHubCount>& hubs() const;
  BodyPose chassis_pose() const;
  const ImuSample& imu() const;
  // Contact forces of the last step, index wheel * n_arcs + arc.
  const std::vector<ArcContact>& arc_contacts() const;
  // Chassis touching anything in the last step.
  bool chassis_contact() const;
  // Largest four-bar loop error of the last step [m]: the distance error of every B-C
  // joint and the anchor gap of every arc hinge (0 for reduced).
  double loop_error_m() const;
  // Largest gap between an outer hub and its seat on the chassis [m]: the hinge's joint
  // error, or the deflection of the bushing (PhysicsParams::axle).
  double axle_error_m() const;
  // How far wheel `wheel`'s suspension slider is below its bump stop [m]; 0 without one.
  double suspension_travel_m(std::size_t wheel) const;

  // For a viewer: the moving parts (robot_parts' order) and their poses now, in the same
  // order. An arc's part frame is its body's: the centre of mass, axes along the chassis'
  // at the start.
  const std::vector<RobotPart>& parts() const;
  void part_poses(std::vector<Pose>& out) const;
  const StaticGeometry& static_geometry() const;
  // Height of the highest static surface (ground or obstacle) under (x, y), as ODE's own
  // colliders see it (a vertical ray); NaN where there is none.
  double probe_ground_m(double x_m, double y_m) const;

  const StepProfile& profile() const;

  class Impl;

 private:
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace wheg::engine
