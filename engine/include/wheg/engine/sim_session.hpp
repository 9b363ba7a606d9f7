#pragma once
// The interactive simulation as a session: core's SessionRunner over the simulation's
// SessionBackend (a SimBackend world, rebuilt on scene changes), with the simulation's
// extension of the session (scenes by name, inline scenes, spawn and remove obstacles).
// Pause freezes time, step runs single ticks, rate sets the pace (0 as fast as it goes),
// reset rebuilds the world with its seed.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <wheg/core/session_runner.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

struct SimSessionConfig {
  RobotDescription robot;
  Scene scene;
  std::filesystem::path asset_dir;   // scenes by name
  std::optional<Fidelity> fidelity;  // overrides the scene's preference
  SessionSettings session;           // controller, period, rate, seed, recordings
};

// Builds the world and the controller; the loop starts with start().
Expected<std::unique_ptr<SessionRunner>> make_sim_session(SimSessionConfig config,
                                                          ControllerCatalog catalog);

}  // namespace wheg::engine
