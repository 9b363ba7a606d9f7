#pragma once
// The controller vocabulary, declared once: a parameter's schema, a controller's schema,
// parameter values by name, and the one range check that net/, the sessions and the plugin
// host all call (so a refusal reads the same wherever it happens).

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>

namespace wheg {

class Controller;

// One controller parameter as the controller's schema describes it.
struct ParamSpec {
  std::string name;
  std::string unit;  // "rad/s", "1", ...
  std::string description;
  double default_value = 0.0;
  double min = 0.0;  // inclusive range
  double max = 0.0;
};

struct ControllerInfo {
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
};

// Parameter values by name; a parameter not named takes its schema default.
using ControllerParams = std::map<std::string, double, std::less<>>;

// The schema entry of `name`, or null.
const ParamSpec* find_param(const ControllerInfo& info, std::string_view name);

// `value` within [spec.min, spec.max] and finite. The error names "params.<name>" and the
// range with its unit; code "out_of_range".
Status validate_param(const ParamSpec& spec, double value);

// Every value known to `info` and in range (an unknown name: code "unknown_name").
Status validate_params(const ControllerInfo& info, const ControllerParams& params);

// `params` with every parameter of the schema present (defaults filled in), in schema order.
std::vector<double> param_vector(const ControllerInfo& info, const ControllerParams& params);

// Makes a controller by name with validated parameters; the robot is bound in by whoever
// builds the catalog (app/ wires the plugin registry in; core never sees a plugin).
using ControllerMaker = std::function<Expected<std::unique_ptr<Controller>>(
    const std::string& name, const ControllerParams& params)>;

}  // namespace wheg
