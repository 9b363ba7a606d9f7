#pragma once
// Where the binary finds its assets and plugins, and how a name or path becomes a file.

#include <filesystem>
#include <string>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::app {

struct Paths {
  std::filesystem::path asset_dir;                 // robots/, scenes/, scenarios/
  std::vector<std::filesystem::path> plugin_dirs;  // the build's plugins, then WHEG_PLUGIN_PATH
};

// WHEG_ASSET_DIR overrides the source tree's assets; WHEG_PLUGIN_PATH (colon-separated)
// adds plugin folders after the build's own.
Paths discover_paths(const char* argv0);

// `spec` is an existing file, or a name looked up as <asset_dir>/<kind>/<name>.json.
Expected<std::filesystem::path> resolve_asset(const Paths& paths, const std::string& kind,
                                              const std::string& spec);

// --robot FILE|NAME; empty spec gives the compiled-in default robot.
Expected<RobotDescription> load_robot(const Paths& paths, const std::string& spec);

}  // namespace wheg::app
