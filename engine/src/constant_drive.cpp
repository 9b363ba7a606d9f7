#include <cmath>

#include <wheg/engine/constant_drive.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/gearing.hpp>
#include <wheg/robot/height_extension.hpp>

namespace wheg::engine {

ConstantDrive::ConstantDrive(const RobotDescription& robot) : robot_(robot) {}

Status ConstantDrive::reset(std::uint64_t /*seed*/, const RobotState& state) {
  for (std::size_t w = 0; w < kWheelCount; ++w) phase_rad_[w] = state.hubs[outer_hub(w)].pos_rad;
  return Status::success();
}

Status ConstantDrive::update(const ControllerInput& input, HubTargets& targets) {
  const DriveCommand& cmd = input.command;
  const FourBar& fb = robot_.wheels[0].four_bar;
  const int n = robot_.wheels[0].n_arcs;
  double offset = kin::rolling_offset_rad(fb);
  double radius = fb.DA_m + fb.tip_radius_m;
  if (cmd.mode == WheelMode::legged) {
    auto x = kin::extension_for_height(fb, n, cmd.h_m);
    if (!x) return Error{x.error().message, "command.h_m"};
    offset = x->offset_below_rad;
    radius = cmd.h_m;
  }
  const auto rates = kin::differential_drive(cmd.v_m_s, cmd.w_rad_s, robot_.half_track_m(), radius);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const double rate = is_left_wheel(w) ? rates.left_rad_s : rates.right_rad_s;
    // The target for the middle of the coming period: ODrive holds a passthrough position
    // for the whole period, so the mean tracking error is then zero.
    const double outer = phase_rad_[w] + 0.5 * rate * input.dt_s;
    phase_rad_[w] += rate * input.dt_s;
    targets.pos_rad[outer_hub(w)] = outer;
    targets.pos_rad[inner_hub(w)] = outer + offset;
    targets.vel_rad_s[outer_hub(w)] = rate;
    targets.vel_rad_s[inner_hub(w)] = rate;
  }
  values_ = {offset, 0.5 * (rates.left_rad_s + rates.right_rad_s)};
  return Status::success();
}

}  // namespace wheg::engine
