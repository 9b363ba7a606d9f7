// Loads one plugin file through the host and drives it for a second: the last step of the
// out-of-tree test (oot_plugin_test.cmake). Exit 0 when the plugin loads with the expected
// ABI version, runs and rolls the wheels forward, and its parameters change as that version
// allows (ABI 2: live, the wheels going on from where they were; ABI 1: "unsupported", so
// that the session recreates it); 1 with a message otherwise.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>

#include <wheg/controllers/host.hpp>

int main(int argc, char** argv) {
  using namespace wheg;
  if (argc != 3) {
    std::cerr << "usage: controller_load_check PLUGIN.so ABI_VERSION\n";
    return 2;
  }
  const auto abi = static_cast<std::uint32_t>(std::strtoul(argv[2], nullptr, 10));
  auto library = controllers::load_plugin(argv[1]);
  if (!library) {
    std::cerr << "refused: " << library.error().describe() << "\n";
    return 1;
  }
  const auto& info = controllers::plugin_info(**library);
  if (info.abi_version != abi || info.live_params != (abi >= 2)) {
    std::cerr << info.name << ": ABI " << info.abi_version
              << (info.live_params ? " with" : " without") << " set_params, expected ABI " << abi
              << "\n";
    return 1;
  }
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
  const auto drive = [&](int ticks) {
    for (int k = 0; k < ticks; ++k) {
      if (auto s = (*controller)->update({0.02, command, state}, targets); !s) {
        std::cerr << "update: " << s.error().describe() << "\n";
        return false;
      }
      for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h].pos_rad = targets.pos_rad[h];
    }
    return true;
  };
  if (!drive(25)) return 1;
  const double before = targets.pos_rad[0];
  const double step = (*controller)->state_values()[0];  // theta_0 after 25 ticks
  const Status changed = (*controller)->set_params({{"speed_scale", 2.0}});
  if (abi >= 2 && !changed) {
    std::cerr << "set_params: " << changed.error().describe() << "\n";
    return 1;
  }
  if (abi < 2 && (changed || changed.error().code != "unsupported")) {
    std::cerr << "set_params on an ABI 1 plugin must say \"unsupported\"\n";
    return 1;
  }
  if (!drive(1)) return 1;
  // Rolling on from where it was, twice as fast (ABI 2) or as before (ABI 1).
  const double expected = before + (abi >= 2 ? 2.0 : 1.0) * (step / 25.0);
  if (std::abs(targets.pos_rad[0] - expected) > 1e-6) {
    std::cerr << "after set_params wheel 0 is at " << targets.pos_rad[0] << " rad, expected "
              << expected << "\n";
    return 1;
  }
  if (!drive(24)) return 1;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    if (!(targets.pos_rad[outer_hub(w)] > 0.5)) {
      std::cerr << "wheel " << w << " did not roll forward\n";
      return 1;
    }
  }
  std::cout << "loaded " << info.name << " from " << info.file.string() << " ("
            << info.params.size() << " parameters, ABI " << info.abi_version << "); wheel 0 at "
            << targets.pos_rad[0] << " rad after 1 s\n";
  return 0;
}
