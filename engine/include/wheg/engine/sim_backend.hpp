#pragma once
// The simulated robot behind the Backend interface: eight ODrive axes driving the hubs of a
// World. advance(dt) runs the physics steps of one control period; the ODrive loops run at
// every physics step, as the firmware's own loop runs faster than the CAN commands.

#include <memory>
#include <vector>

#include <wheg/core/backend.hpp>
#include <wheg/engine/actuator.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sensors.hpp>
#include <wheg/engine/world.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

struct SimOptions {
  WorldOptions world{};
  double pose_rate_hz = 100.0;  // motion-capture rate of RobotState::body_pose
  bool record_poses = true;     // keep every pose sample (pose_trace())
};

class SimBackend final : public Backend {
 public:
  SimBackend(RobotDescription robot, Scene scene, SimOptions options = {});
  ~SimBackend() override;

  // Builds the world afresh (the same seed gives the same run), motors idle.
  Status configure() override;
  // Closed loop on every axis, holding the measured position.
  Status activate() override;
  Status read(RobotState& state) override;
  Status write(const HubTargets& targets) override;
  // Any control mode per axis, motor side, indexed as the hubs (what an ODrive firmware model
  // such as `wheg odrive-emu --sim` hands over after its input stage).
  Status write_setpoints(const std::array<AxisSetpoint, kHubCount>& setpoints);
  // dt_s must be a whole number of physics steps.
  Status advance(double dt_s) override;
  void stop() noexcept override;

  // Null before configure().
  World* world() { return world_.get(); }
  const World* world() const { return world_.get(); }
  const std::vector<OdriveAxis>& axes() const { return axes_; }
  const std::vector<PoseSample>& pose_trace() const { return poses_; }
  const PoseSample& last_pose() const { return last_pose_; }
  const RobotDescription& robot() const { return robot_; }
  const Scene& scene() const { return scene_; }
  const SimOptions& options() const { return options_; }

 private:
  void sample_pose();

  RobotDescription robot_;
  Scene scene_;
  SimOptions options_;
  std::unique_ptr<World> world_;
  std::vector<OdriveAxis> axes_;
  std::vector<PoseSample> poses_;
  PoseSample last_pose_{};
  std::uint64_t steps_ = 0;
  std::uint64_t steps_per_pose_ = 10;
};

}  // namespace wheg::engine
