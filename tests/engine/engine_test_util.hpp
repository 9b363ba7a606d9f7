#pragma once
// Shared helpers of the engine tests: load a shipped scene, drive it with ConstantDrive
// through the real ControlLoop and SimBackend.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/rotation.hpp>
#include <wheg/engine/constant_drive.hpp>
#include <wheg/engine/run_stats.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_backend.hpp>

namespace wheg::engine::test {

inline const std::filesystem::path kAssets(WHEG_ASSET_DIR);

inline RobotDescription paper_robot() {
  auto r = default_robot_description();
  EXPECT_TRUE(r.ok());
  return *r;
}

inline Scene scene(const std::string& name) {
  auto s = load_scene_spec(kAssets, name);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  return s.ok() ? *s : Scene{};
}

struct DriveResult {
  Status status;
  RunStats stats;
  double loop_error_max_m = 0.0;
  double t_end_s = 0.0;
  std::vector<PoseSample> poses;
  std::array<HubState, kHubCount> hubs{};
  BodyPose final_pose{};
  double z_max_m = -1e9;  // chassis, over the 100 Hz samples
  double x_max_m = -1e9;
};

// Yaw of a pose [rad].
inline double yaw_of(const BodyPose& p) {
  return math::yaw_rad(p.q_world_body);
}

struct DriveSpec {
  Fidelity fidelity = Fidelity::articulated;
  DriveCommand command{0.15, 0.0, 0.10, WheelMode::legged};
  double duration_s = 3.0;
  double settle_s = 0.5;  // motors holding still first; excluded from the stats
  std::uint64_t seed = 1;
  double period_s = 0.02;
};

inline DriveResult drive(const Scene& sc, const DriveSpec& spec) {
  const RobotDescription robot = paper_robot();
  SimOptions options;
  options.world.fidelity = spec.fidelity;
  options.world.seed = spec.seed;
  if (!sc.start.height_m && spec.command.mode == WheelMode::legged) {
    RobotStart start = sc.start;
    start.height_m = spec.command.h_m;
    options.world.start = start;
  }
  SimBackend backend(robot, sc, options);
  ConstantDrive controller(robot);
  ControlLoop loop(backend, controller, spec.period_s);
  DriveResult r;
  r.status = loop.start(spec.seed);
  if (!r.status) return r;
  DriveCommand hold = spec.command;
  hold.v_m_s = 0.0;
  hold.w_rad_s = 0.0;
  const auto settle_ticks = static_cast<int>(std::lround(spec.settle_s / spec.period_s));
  const auto ticks = static_cast<int>(std::lround(spec.duration_s / spec.period_s));
  for (int i = 0; i < settle_ticks + ticks; ++i) {
    r.status = loop.tick(i < settle_ticks ? hold : spec.command);
    if (!r.status) break;
    if (i >= settle_ticks) {
      r.loop_error_max_m = std::max(r.loop_error_max_m, backend.world()->loop_error_m());
    }
  }
  r.t_end_s = backend.world()->time_s();
  r.poses = backend.pose_trace();
  for (const auto& p : r.poses) {
    r.z_max_m = std::max(r.z_max_m, p.pose.p_world_body_m[2]);
    r.x_max_m = std::max(r.x_max_m, p.pose.p_world_body_m[0]);
  }
  r.hubs = backend.world()->hubs();
  r.final_pose = backend.world()->chassis_pose();
  r.stats = run_stats(r.poses, backend.world()->static_geometry(),
                      robot.wheels[0].p_body_wheel_m[2], spec.settle_s + 0.5);
  return r;
}

}  // namespace wheg::engine::test
