#pragma once
// What the simulated sensors report.

#include <wheg/core/robot_state.hpp>
#include <wheg/engine/geometry.hpp>

namespace wheg::engine {

// A strapdown IMU on the chassis at its centre of mass, sampled every physics step.
struct ImuSample {
  double t_s = 0.0;
  Vec3 gyro_body_rad_s{0.0, 0.0, 0.0};  // angular velocity in the chassis frame
  Vec3 accel_body_m_s2{0.0, 0.0, 0.0};  // specific force (gravity reads +g up at rest)
  Quat q_world_body{1.0, 0.0, 0.0, 0.0};
};

// The chassis pose as motion capture reports it (the paper's OptiTrack, 100 Hz).
struct PoseSample {
  double t_s = 0.0;
  BodyPose pose{};
};

// The contact force on one arc in the last physics step (world frame, on the arc).
struct ArcContact {
  Vec3 f_world_n{0.0, 0.0, 0.0};
  double normal_n = 0.0;  // sum of the normal components
  int contacts = 0;
};

}  // namespace wheg::engine
