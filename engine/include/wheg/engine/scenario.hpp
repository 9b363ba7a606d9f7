#pragma once
// A scenario: robot, scene, controller, a timeline of commands, trials and the expectations
// on the metrics (docs/scenarios.md). Parsing checks types, ranges and unknown keys; loading
// resolves and reads the robot and the scene; preparing checks everything that needs the
// robot (reachable heights) and the controller (installed, accepts its parameters and every
// command of the timeline), so that a bad file is refused before any trial runs.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/controller.hpp>
#include <wheg/core/controller_params.hpp>
#include <wheg/core/drive_command.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/metrics.hpp>
#include <wheg/engine/physics_override.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::engine {

// From t_s on (simulation time, seconds from the start of the trial) the command is
// `command`. Fields an entry leaves out keep their previous value.
struct TimelineEntry {
  double t_s = 0.0;
  DriveCommand command{};
  bool operator==(const TimelineEntry&) const = default;
};

// Overrides of the scene's start; unset fields keep the scene's.
struct StartOverride {
  std::optional<std::array<double, 2>> position_m;
  std::optional<double> yaw_rad;
  std::optional<double> height_m;  // arcs opened for this wheel-centre height
  bool collapsed = false;          // arcs collapsed (rolling), whatever the scene says
  // Each trial draws the outer hub angles uniformly from one step (2 pi / N) with the trial
  // seed: the wheels start at random relative angles, as a robot put down by hand does.
  bool random_outer_hub = false;
  // Each trial adds to every wheel's outer hub angle an offset drawn uniformly from
  // (-a, a) with the trial seed: the authors' Webots start (a = 0.15 rad). Not with
  // random_outer_hub.
  std::optional<double> random_outer_hub_rad;
  bool operator==(const StartOverride&) const = default;
};

// Parameter values by name: the one type of core/controller_params.hpp.
using ControllerParams = wheg::ControllerParams;

struct Scenario {
  std::string name;   // the file name without .json
  std::string group;  // the name of the folder holding it ("paper")
  std::string description;
  std::filesystem::path file;        // empty when parsed from text
  std::string robot_spec;            // "" for the compiled-in robot
  std::string scene_spec;            // a name in assets/scenes/ or a path
  std::optional<Fidelity> fidelity;  // unset: the scene's preference, else articulated
  PhysicsOverride physics;           // laid over the scene's physics (the axle, the step)
  std::string controller;
  ControllerParams params;
  StartOverride start{};
  std::vector<TimelineEntry> timeline;  // sorted by t_s, first at 0
  double duration_s = 10.0;
  double metrics_from_s = 1.0;
  int trials = 1;
  std::uint64_t seed = 1;
  std::vector<std::string> metrics;  // the metric names to report (default: all that apply)
  VarianceReference variance = VarianceReference::about_y0;
  std::optional<CrossingGoal> goal;
  std::optional<TurnWindow> turn_window;  // enables the turn_* metrics
  std::optional<ClimbBlock> climb;        // enables the climb_* metrics
  std::vector<Expectation> expectations;
  bool operator==(const Scenario&) const = default;
};

// Parses and validates a scenario document. `name` becomes Scenario::name. Errors name the
// JSON path ("timeline[2].h_m: must be in [0.05, 0.11]") and, through the caller, the file.
Expected<Scenario> parse_scenario(std::string_view json_text, std::string name);
Expected<Scenario> load_scenario(const std::filesystem::path& file);

// The command in force at time t_s.
DriveCommand command_at(const Scenario& scenario, double t_s);

// Creates a controller by name for a robot; app/ wires the plugin registry in. Called from
// worker threads, one call at a time (the runner serialises them).
using ControllerFactory = std::function<Expected<std::unique_ptr<Controller>>(
    const std::string& name, const ControllerParams& params, const RobotDescription& robot)>;

// A scenario with its robot and scene read and every check done.
struct PreparedScenario {
  Scenario scenario;
  RobotDescription robot;
  Scene scene;
  Fidelity fidelity = Fidelity::articulated;
};

struct PrepareOptions {
  std::filesystem::path asset_dir;    // robots/ and scenes/ by name
  std::optional<int> trials;          // overrides every scenario's
  std::optional<std::uint64_t> seed;  // overrides every scenario's
  std::optional<Fidelity> fidelity;   // overrides every scenario's
  // The control period the trials will run at (RunOptions::control_period_s): the
  // pre-check feeds the controller this dt.
  double control_period_s = 0.02;
};

// Resolves the robot and the scene (names in asset_dir, or paths relative to the scenario's
// folder), checks every timeline height (and the start height) against the robot's height
// range, creates the controller once with its parameters and feeds it every command of the
// timeline at options.control_period_s (so that an uninstalled controller, a bad parameter
// or a command it refuses is caught now). Errors carry the scenario file in the field:
// "<file>: timeline[1].h_m"; a parameter the factory refuses (Error::code "unknown_name",
// "out_of_range" or "bad_parameter") is "<file>: controller.params[.<name>]".
Expected<PreparedScenario> prepare_scenario(const Scenario& scenario, const PrepareOptions& options,
                                            const ControllerFactory& factory);

// Trial seeds: a deterministic function of the scenario seed and the trial index
// (splitmix64), so that trial 3 is the same run whatever the number of trials or workers.
std::uint64_t trial_seed(std::uint64_t scenario_seed, int trial_index);

// Scenario files of a path: the file itself, or every *.json under a folder (recursively,
// sorted by path). Error when the path does not exist or a folder holds none.
Expected<std::vector<std::filesystem::path>> scenario_files(const std::filesystem::path& path);

}  // namespace wheg::engine
