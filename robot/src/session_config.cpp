#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_json.hpp>
#include <wheg/robot/session_config.hpp>

namespace wheg {

SessionRunnerConfig session_runner_config(const RobotDescription& robot, SessionSettings settings) {
  SessionRunnerConfig config;
  config.settings = std::move(settings);
  config.robot_name = robot.name;
  const kin::HeightRange range = kin::height_range(robot);
  config.limits.h_min_m = range.min_m;
  config.limits.h_max_m = range.max_m;
  config.robot_json = robot_to_json(robot).dump();
  return config;
}

}  // namespace wheg
