#pragma once
// The host side of controller plugins: loading and checking shared libraries, the registry
// of plugins found in the plugin folders, and wheg::Controller around a loaded plugin.
//
// A library is refused, with an Error naming the file (Error::field) and the reason, when
// it cannot be opened, lacks the entry point, speaks another ABI version, has a malformed
// table or parameter schema, or repeats a name already loaded. A running controller is
// stopped (update returns the same error until reset) when the plugin reports an internal
// error, lets an exception escape, or produces a non-finite target or state value.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/controller.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::controllers {

struct ParamSpec {
  std::string name;
  std::string unit;
  std::string description;
  double default_value = 0.0;
  double min_value = 0.0;
  double max_value = 0.0;
};

struct PluginInfo {
  std::string name;
  std::string description;
  std::filesystem::path file;
  std::vector<ParamSpec> params;
  std::vector<std::string> state_names;
};

// Parameter overrides by name; the rest take the schema's defaults.
using ParamValues = std::map<std::string, double, std::less<>>;

class PluginLibrary;  // an opened, checked shared library (kept open by its controllers)

// The numbers the host passes to plugins for a robot (wheg_robot_facts without pointers).
struct RobotFacts {
  std::array<int, kWheelCount> n_arcs{};
  double half_track_m = 0.0;
  double wheel_base_m = 0.0;
  std::array<double, kWheelCount> tip_radius_m{};
  double height_min_m = 0.0;  // intersection of every wheel's kin::height_range
  double height_max_m = 0.0;
  std::array<double, kWheelCount> rolling_offset_rad{};
  std::array<double, kWheelCount> rolling_radius_m{};  // DA + tip radius, arcs collapsed
};
Expected<RobotFacts> robot_facts(const RobotDescription& robot);

// Opens and checks one plugin file.
Expected<std::shared_ptr<const PluginLibrary>> load_plugin(const std::filesystem::path& file);
const PluginInfo& plugin_info(const PluginLibrary& library);

// A controller around `library`'s plugin for `robot`. Parameters are range-checked against
// the schema; an unknown name is refused.
Expected<std::unique_ptr<Controller>> create_controller(
    std::shared_ptr<const PluginLibrary> library, const RobotDescription& robot,
    const ParamValues& params = {});

class Registry {
 public:
  // Loads every *.so file of each folder in turn (sorted by file name). The first plugin of
  // a name wins; later ones are refused as duplicates. A folder that does not exist is
  // reported as refused too.
  static Registry scan(const std::vector<std::filesystem::path>& folders);

  // Loads one more file; refused files are kept in refused() and returned as the error.
  Status add(const std::filesystem::path& file);

  std::vector<PluginInfo> plugins() const;
  const PluginInfo* find(std::string_view name) const;
  // Files refused while scanning: field = file, message = reason.
  const std::vector<Error>& refused() const { return refused_; }

  Expected<std::unique_ptr<Controller>> create(std::string_view name, const RobotDescription& robot,
                                               const ParamValues& params = {}) const;

 private:
  std::vector<std::shared_ptr<const PluginLibrary>> libraries_;
  std::vector<Error> refused_;
};

// "name=value,name=value" as given on the command line.
Expected<ParamValues> parse_param_list(std::string_view text);

}  // namespace wheg::controllers
