// Loads one plugin file through the host and drives it for a second: the last step of the
// out-of-tree test (oot_plugin_test.cmake). Exit 0 when the plugin loads, runs and rolls the
// wheels forward; 1 with a message otherwise.

#include <cmath>
#include <iostream>

#include <wheg/controllers/host.hpp>

int main(int argc, char** argv) {
  using namespace wheg;
  if (argc != 2) {
    std::cerr << "usage: controller_load_check PLUGIN.so\n";
    return 2;
  }
  auto library = controllers::load_plugin(argv[1]);
  if (!library) {
    std::cerr << "refused: " << library.error().describe() << "\n";
    return 1;
  }
  const auto& info = controllers::plugin_info(**library);
  auto robot = default_robot_description();
  if (!robot) {
    std::cerr << robot.error().describe() << "\n";
    return 1;
  }
  auto controller = controllers::create_controller(*library, *robot);
  if (!controller) {
    std::cerr << "create: " << controller.error().describe() << "\n";
    return 1;
  }
  RobotState state;
  if (auto s = (*controller)->reset(1, state); !s) {
    std::cerr << "reset: " << s.error().describe() << "\n";
    return 1;
  }
  HubTargets targets;
  const DriveCommand command{0.15, 0.0, 0.10, WheelMode::rolling};
  for (int k = 0; k < 50; ++k) {
    if (auto s = (*controller)->update({0.02, command, state}, targets); !s) {
      std::cerr << "update: " << s.error().describe() << "\n";
      return 1;
    }
    for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h].pos_rad = targets.pos_rad[h];
  }
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    if (!(targets.pos_rad[outer_hub(w)] > 0.5)) {
      std::cerr << "wheel " << w << " did not roll forward\n";
      return 1;
    }
  }
  std::cout << "loaded " << info.name << " from " << info.file.string() << " ("
            << info.params.size() << " parameters); wheel 0 at " << targets.pos_rad[0]
            << " rad after 1 s\n";
  return 0;
}
