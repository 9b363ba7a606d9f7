#include <cmath>
#include <string>

#include <wheg/engine/sim_backend.hpp>

namespace wheg::engine {

SimBackend::SimBackend(RobotDescription robot, Scene scene, SimOptions options)
    : robot_(std::move(robot)), scene_(std::move(scene)), options_(options) {}

SimBackend::~SimBackend() = default;

Status SimBackend::configure() {
  world_.reset();
  poses_.clear();
  steps_ = 0;
  auto w = World::create(robot_, scene_, options_.world);
  if (!w) return w.error();
  world_ = std::move(w).value();
  axes_.assign(kHubCount, OdriveAxis(robot_.motor));
  const double steps_per_pose = 1.0 / (options_.pose_rate_hz * world_->step_s());
  steps_per_pose_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(steps_per_pose)));
  if (options_.record_poses) poses_.reserve(4096);
  sample_pose();
  return Status::success();
}

Status SimBackend::activate() {
  if (!world_) return Error{"configure() first", "backend"};
  std::array<double, kHubCount> hub{};
  for (std::size_t i = 0; i < kHubCount; ++i) hub[i] = world_->hubs()[i].pos_rad;
  const auto motor = world_->drivetrain().motor_from_hub(hub);
  for (std::size_t i = 0; i < kHubCount; ++i) axes_[i].enable(motor[i]);
  return Status::success();
}

Status SimBackend::read(RobotState& state) {
  if (!world_) return Error{"configure() first", "backend"};
  state.t_s = world_->time_s();
  state.hubs = world_->hubs();
  state.has_body_pose = true;
  state.body_pose = last_pose_.pose;
  return Status::success();
}

Status SimBackend::write(const HubTargets& targets) {
  if (!world_) return Error{"configure() first", "backend"};
  // Set_Input_Pos on every axis: hub targets through the gearing to the motor side.
  const auto pos = world_->drivetrain().motor_from_hub(targets.pos_rad);
  const auto vel = world_->drivetrain().motor_from_hub(targets.vel_rad_s);
  for (std::size_t i = 0; i < kHubCount; ++i) axes_[i].set_input(pos[i], vel[i]);
  return Status::success();
}

Status SimBackend::write_setpoints(const std::array<AxisSetpoint, kHubCount>& setpoints) {
  if (!world_) return Error{"configure() first", "backend"};
  for (std::size_t i = 0; i < kHubCount; ++i) axes_[i].set_setpoint(setpoints[i]);
  return Status::success();
}

Status SimBackend::advance(double dt_s) {
  if (!world_) return Error{"configure() first", "backend"};
  const double h = world_->step_s();
  const double n_real = dt_s / h;
  const auto n = static_cast<long long>(std::llround(n_real));
  if (n < 1 || std::fabs(n_real - static_cast<double>(n)) > 1e-6) {
    return Error{"must be a whole number of physics steps of " + std::to_string(h) + " s (got " +
                     std::to_string(dt_s) + " s)",
                 "dt_s"};
  }
  const Drivetrain& drive = world_->drivetrain();
  for (long long k = 0; k < n; ++k) {
    std::array<double, kHubCount> pos{};
    std::array<double, kHubCount> vel{};
    const auto& hubs = world_->hubs();
    for (std::size_t i = 0; i < kHubCount; ++i) {
      pos[i] = hubs[i].pos_rad;
      vel[i] = hubs[i].vel_rad_s;
    }
    const auto motor_pos = drive.motor_from_hub(pos);
    const auto motor_vel = drive.motor_from_hub(vel);
    std::array<double, kHubCount> torque{};
    for (std::size_t i = 0; i < kHubCount; ++i) {
      torque[i] = axes_[i].update(motor_pos[i], motor_vel[i], h);
    }
    world_->set_motor_torques(torque);
    if (auto s = world_->step(); !s) {
      for (auto& a : axes_) a.idle();
      return s;
    }
    if (++steps_ % steps_per_pose_ == 0) sample_pose();
  }
  return Status::success();
}

void SimBackend::stop() noexcept {
  for (auto& a : axes_) a.idle();
  if (world_) world_->set_motor_torques({});
}

void SimBackend::sample_pose() {
  last_pose_.t_s = world_->time_s();
  last_pose_.pose = world_->chassis_pose();
  if (options_.record_poses) poses_.push_back(last_pose_);
}

}  // namespace wheg::engine
