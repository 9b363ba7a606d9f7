#pragma once
// The host side of controller plugins: loading and checking shared libraries, the registry
// of plugins found in the plugin folders, and wheg::Controller around a loaded plugin.
//
// A library is refused, with an Error naming the file (Error::field) and the reason, when
// it cannot be opened, lacks the entry point, speaks an ABI version this host does not load
// (it loads WHEG_CONTROLLER_ABI_VERSION_MIN to WHEG_CONTROLLER_ABI_VERSION), has a malformed
// table or parameter schema, or repeats a name already loaded. A running controller is
// stopped (update returns the same error until reset) when the plugin reports an internal
// error, lets an exception escape, or produces a non-finite target or state value.
//
// Parameters use the one vocabulary of core/controller_params.hpp: wheg::ParamSpec in the
// schema, wheg::ControllerParams for values, wheg::validate_params for the range check. The
// errors carry Error::code: "unknown_name", "out_of_range" (field "params.<name>"),
// "bad_parameter" (the plugin refused a value), "unsupported" (set_params on a plugin that
// cannot), and for the plugin's other wheg_status codes "bad_command", "bad_robot",
// "bad_input", "internal".

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/controller.hpp>
#include <wheg/core/controller_params.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::controllers {

// A plugin's schema (name, description, parameters) as the sessions see it, plus where it
// came from and what it reports.
struct PluginInfo : ControllerInfo {
  std::filesystem::path file;
  std::vector<std::string> state_names;
  std::uint32_t abi_version = 0;  // as the table says
  bool live_params = false;       // set_params changes parameters without a reset
};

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
// the schema (validate_params); an unknown name is refused; the rest take their defaults.
// Its set_params changes them on the live instance (ABI 2 plugins with set_params), or
// returns code "unsupported" (the caller then creates a new controller).
Expected<std::unique_ptr<Controller>> create_controller(
    std::shared_ptr<const PluginLibrary> library, const RobotDescription& robot,
    const ControllerParams& params = {});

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
                                               const ControllerParams& params = {}) const;

 private:
  std::vector<std::shared_ptr<const PluginLibrary>> libraries_;
  std::vector<Error> refused_;
};

// "name=value,name=value" as given on the command line.
Expected<ControllerParams> parse_param_list(std::string_view text);

}  // namespace wheg::controllers
