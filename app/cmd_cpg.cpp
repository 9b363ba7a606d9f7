// `wheg cpg`: runs one controller alone (no physics: the targets are fed back as the
// measured hubs) and prints its time series and a steady-state summary.

#include <cmath>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>

#include <wheg/controllers/host.hpp>
#include <wheg/robot/four_bar.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

constexpr const char* kName = "cpg";

struct Options {
  std::string controller;
  DriveCommand command;
  double duration_s = 10.0;
  double dt_s = 0.02;
  std::uint64_t seed = 1;
  std::string robot;
  std::string format = "csv";
  ControllerParams params;
};

Expected<Options> parse(Args& args) {
  Options o;
  auto name = args.text("controller");
  auto v = args.number_or("v", 0.15, Range::closed(-5.0, 5.0));
  auto w = args.number_or("w", 0.0, Range::closed(-20.0, 20.0));
  auto h = args.number_or("h", 0.10, Range::positive());
  const std::string mode = args.text_or("mode", "legged");
  auto duration = args.number_or("duration", 10.0, {0.0, 3600.0, true, false});
  auto dt = args.number_or("dt", 0.02, {0.0, 0.1, true, false});
  auto seed = args.integer_or("seed", 1, 0, std::numeric_limits<long long>::max());
  o.robot = args.text_or("robot", "");
  o.format = args.text_or("format", "csv");
  const std::string param_text = args.text_or("param", "");
  if (auto s = args.finish(); !s) return s.error();
  if (!name || name->empty()) return Error{"is required (see wheg controllers)", "--controller"};
  for (const auto* e : {&v, &w, &h, &duration, &dt}) {
    if (!*e) return e->error();
  }
  if (!seed) return seed.error();
  const auto parsed_mode = parse_wheel_mode(mode);
  if (!parsed_mode) return Error{"must be legged or rolling (got \"" + mode + "\")", "--mode"};
  if (o.format != "csv" && o.format != "json") {
    return Error{"must be csv or json (got \"" + o.format + "\")", "--format"};
  }
  if (*duration / *dt > 1e6) return Error{"more than 10^6 ticks: raise --dt", "--duration"};
  auto params = controllers::parse_param_list(param_text);
  if (!params) return params.error();
  o.controller = *name;
  o.command = DriveCommand{*v, *w, *h, *parsed_mode};
  o.duration_s = *duration;
  o.dt_s = *dt;
  o.seed = static_cast<std::uint64_t>(*seed);
  o.params = std::move(*params);
  return o;
}

// Index of a state value by name, or -1.
int find_state(const Controller& c, const std::string& name) {
  const auto names = c.state_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

double wrap_2pi(double x) {
  const double two_pi = 2.0 * std::numbers::pi;
  double r = std::fmod(x, two_pi);
  if (r < 0.0) r += two_pi;
  return r >= two_pi ? 0.0 : r;
}

}  // namespace

const char* cmd_cpg_summary() {
  return "run one controller alone (no physics) and print its time series";
}

int cmd_cpg(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out << "usage: wheg cpg --controller NAME [--v M_S] [--w RAD_S] [--h M]\n"
               "                [--mode legged|rolling] [--duration S] [--dt S] [--seed N]\n"
               "                [--robot FILE|NAME] [--param NAME=VALUE,...] [--format csv|json]\n"
               "Integrates the controller with its targets fed back as the measured hubs (no\n"
               "physics), starting with the arcs collapsed. Defaults: v 0.15 m/s, w 0, h 0.10 m,\n"
               "legged, 10 s at dt 0.02 s, seed 1. Prints t, each oscillator's phase and\n"
               "frequency and each wheel's outer and inner hub targets; JSON ends with a summary\n"
               "(steady-state wheel rates over the second half of the run, phase offsets of\n"
               "wheels 0-3 from wheel 0 at the end, wrapped to [0, 2 pi)).\n";
    return kExitOk;
  }
  auto opts = parse(ctx.args);
  if (!opts) return report_bad_input(ctx, kName, opts.error());
  auto robot = load_robot(ctx.paths, opts->robot);
  if (!robot) return report_bad_input(ctx, kName, robot.error());
  const auto registry = controllers::Registry::scan(ctx.paths.plugin_dirs);
  auto controller = registry.create(opts->controller, *robot, opts->params);
  if (!controller) {
    const Error& e = controller.error();
    return report_bad_input(
        ctx, kName, e.field == opts->controller ? Error{e.message, "--controller " + e.field} : e);
  }
  Controller& ctl = **controller;

  // Start as the paper's trials do: arcs collapsed (rolling offset), hubs at zero.
  RobotState state;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    state.hubs[inner_hub(i)].pos_rad = kin::rolling_offset_rad(robot->wheels[i].four_bar);
  }
  if (auto s = ctl.reset(opts->seed, state); !s) return report_bad_input(ctx, kName, s.error());

  std::array<int, kWheelCount> phase_index{}, freq_index{};
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    phase_index[i] = find_state(ctl, "phase_" + std::to_string(i) + "_rad");
    freq_index[i] = find_state(ctl, "freq_" + std::to_string(i) + "_rad_s");
  }
  std::vector<std::string> columns{"t_s"};
  for (std::size_t i = 0; i < kWheelCount; ++i)
    columns.push_back("phase_" + std::to_string(i) + "_rad");
  for (std::size_t i = 0; i < kWheelCount; ++i)
    columns.push_back("freq_" + std::to_string(i) + "_rad_s");
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    columns.push_back("outer_" + std::to_string(i) + "_rad");
    columns.push_back("inner_" + std::to_string(i) + "_rad");
  }

  const auto ticks = static_cast<std::size_t>(std::llround(opts->duration_s / opts->dt_s));
  const std::size_t window_start = ticks / 2;
  std::vector<std::vector<double>> rows;
  rows.reserve(ticks);
  std::array<double, kWheelCount> outer_at_window{};
  std::array<double, kWheelCount> offset_min, offset_max;
  offset_min.fill(std::numeric_limits<double>::infinity());
  offset_max.fill(-std::numeric_limits<double>::infinity());
  HubTargets targets;
  for (std::size_t k = 0; k < ticks; ++k) {
    const ControllerInput input{opts->dt_s, opts->command, state};
    if (auto s = ctl.update(input, targets); !s) {
      const bool refused = s.error().field == "command" || s.error().field == "input";
      ctx.err << "wheg " << kName << ": " << s.error().describe() << "\n";
      return refused ? kExitBadInput : kExitFailed;
    }
    state.t_s = static_cast<double>(k + 1) * opts->dt_s;
    for (std::size_t h = 0; h < kHubCount; ++h) {
      state.hubs[h] = HubState{targets.pos_rad[h], targets.vel_rad_s[h]};
    }
    const auto values = ctl.state_values();
    const auto value = [&](int index) {
      return index >= 0 ? values[static_cast<std::size_t>(index)]
                        : std::numeric_limits<double>::quiet_NaN();
    };
    std::vector<double> row{state.t_s};
    for (std::size_t i = 0; i < kWheelCount; ++i) row.push_back(value(phase_index[i]));
    for (std::size_t i = 0; i < kWheelCount; ++i) row.push_back(value(freq_index[i]));
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      row.push_back(targets.pos_rad[outer_hub(i)]);
      row.push_back(targets.pos_rad[inner_hub(i)]);
    }
    rows.push_back(std::move(row));
    if (k + 1 == window_start || (window_start == 0 && k == 0)) {
      for (std::size_t i = 0; i < kWheelCount; ++i)
        outer_at_window[i] = targets.pos_rad[outer_hub(i)];
    }
    if (k + 1 > window_start) {
      for (std::size_t i = 0; i < kWheelCount; ++i) {
        const double e = targets.pos_rad[inner_hub(i)] - targets.pos_rad[outer_hub(i)];
        offset_min[i] = std::min(offset_min[i], e);
        offset_max[i] = std::max(offset_max[i], e);
      }
    }
  }

  if (opts->format == "csv") {
    for (std::size_t c = 0; c < columns.size(); ++c) ctx.out << (c ? "," : "") << columns[c];
    ctx.out << "\n" << std::setprecision(10);
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) {
        ctx.out << (c ? "," : "");
        if (std::isfinite(row[c])) ctx.out << row[c];
      }
      ctx.out << "\n";
    }
    return kExitOk;
  }

  nlohmann::ordered_json doc;
  doc["controller"] = ctl.name();
  doc["robot"] = robot->name;
  doc["command"] = {{"v_m_s", opts->command.v_m_s},
                    {"w_rad_s", opts->command.w_rad_s},
                    {"h_m", opts->command.h_m},
                    {"mode", std::string(to_string(opts->command.mode))}};
  doc["dt_s"] = opts->dt_s;
  doc["duration_s"] = opts->duration_s;
  doc["seed"] = opts->seed;
  doc["columns"] = columns;
  nlohmann::ordered_json data = nlohmann::ordered_json::array();
  for (const auto& row : rows) {
    nlohmann::ordered_json r = nlohmann::ordered_json::array();
    for (double x : row) r.push_back(std::isfinite(x) ? nlohmann::ordered_json(x) : nullptr);
    data.push_back(std::move(r));
  }
  doc["rows"] = std::move(data);

  nlohmann::ordered_json summary;
  const double window_s = static_cast<double>(ticks - window_start) * opts->dt_s;
  std::vector<double> rates, offsets, e_min, e_max;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    rates.push_back(ticks > 0 ? (targets.pos_rad[outer_hub(i)] - outer_at_window[i]) / window_s
                              : 0.0);
    const auto values = ctl.state_values();
    if (phase_index[0] >= 0 && phase_index[i] >= 0) {
      offsets.push_back(wrap_2pi(values[static_cast<std::size_t>(phase_index[i])] -
                                 values[static_cast<std::size_t>(phase_index[0])]));
    }
    e_min.push_back(offset_min[i]);
    e_max.push_back(offset_max[i]);
  }
  summary["window_s"] = window_s;
  summary["wheel_rate_rad_s"] = rates;
  summary["phase_offsets_rad"] = offsets;
  summary["hub_offset_min_rad"] = e_min;
  summary["hub_offset_max_rad"] = e_max;
  doc["summary"] = std::move(summary);
  ctx.out << doc.dump(1) << "\n";
  return kExitOk;
}

}  // namespace wheg::app
