#pragma once
// The simplest drive there is: every wheel turns at a constant rate (differential for a yaw
// rate) with a constant hub offset, like the paper's direct-drive baseline with fixed
// spokes. Used by `wheg sim`, the engine tests and the benchmarks; not a CPG.

#include <array>
#include <span>
#include <string>

#include <wheg/core/controller.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

class ConstantDrive final : public Controller {
 public:
  explicit ConstantDrive(const RobotDescription& robot);

  std::string_view name() const override { return "constant-drive"; }
  Status reset(std::uint64_t seed, const RobotState& state) override;
  // The offset holds a tip straight below at the commanded height (legged), or collapses
  // the arcs (rolling); the wheel rate is v / h for a wheel-centre height h.
  Status update(const ControllerInput& input, HubTargets& targets) override;
  std::span<const std::string> state_names() const override { return names_; }
  std::span<const double> state_values() const override { return values_; }

 private:
  RobotDescription robot_;
  std::array<double, kWheelCount> phase_rad_{};  // outer hub target of each wheel
  std::array<std::string, 2> names_{"offset_rad", "wheel_rate_rad_s"};
  std::array<double, 2> values_{};
};

}  // namespace wheg::engine
