#include <cmath>
#include <cstdio>

#include <wheg/core/controller_params.hpp>

namespace wheg {
namespace {

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

}  // namespace

const ParamSpec* find_param(const ControllerInfo& info, std::string_view name) {
  for (const ParamSpec& spec : info.params) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

Status validate_param(const ParamSpec& spec, double value) {
  if (std::isfinite(value) && value >= spec.min && value <= spec.max) return {};
  std::string range = "must be in [" + number(spec.min) + ", " + number(spec.max) + "]";
  if (!spec.unit.empty() && spec.unit != "1") range += " " + spec.unit;
  return Error{range, "params." + spec.name, "out_of_range"};
}

Status validate_params(const ControllerInfo& info, const ControllerParams& params) {
  for (const auto& [name, value] : params) {
    const ParamSpec* spec = find_param(info, name);
    if (spec == nullptr) {
      return Error{"no such parameter of " + info.name, "params." + name, "unknown_name"};
    }
    if (auto s = validate_param(*spec, value); !s) return s;
  }
  return {};
}

std::vector<double> param_vector(const ControllerInfo& info, const ControllerParams& params) {
  std::vector<double> values;
  values.reserve(info.params.size());
  for (const ParamSpec& spec : info.params) {
    const auto it = params.find(spec.name);
    values.push_back(it != params.end() ? it->second : spec.default_value);
  }
  return values;
}

}  // namespace wheg
