#pragma once
// The robot's part of a session's configuration, the same for the simulation and the real
// robot: its name, the drive limits its kinematics reach, its description as JSON.

#include <wheg/core/session_runner.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg {

SessionRunnerConfig session_runner_config(const RobotDescription& robot, SessionSettings settings);

}  // namespace wheg
