// `wheg robot`: load and validate a robot description, print it as JSON.

#include <nlohmann/json.hpp>
#include <ostream>

#include "command.hpp"

namespace wheg::app {
namespace {

nlohmann::json axis_json(const AxisDrive& a) {
  return {{"node_id", a.node_id}, {"belt_ratio", a.belt_ratio}, {"direction", a.direction}};
}

nlohmann::json robot_json(const RobotDescription& r) {
  nlohmann::json wheels = nlohmann::json::array();
  for (const auto& w : r.wheels) {
    const auto& fb = w.four_bar;
    wheels.push_back({{"name", w.name},
                      {"p_body_wheel_m", w.p_body_wheel_m},
                      {"n_arcs", w.n_arcs},
                      {"four_bar",
                       {{"AB_m", fb.AB_m},
                        {"CB_m", fb.CB_m},
                        {"DC_m", fb.DC_m},
                        {"DA_m", fb.DA_m},
                        {"AP_m", fb.AP_m},
                        {"tip_radius_m", fb.tip_radius_m},
                        {"alpha_AB_rad", fb.alpha_AB_rad}}},
                      {"outer_axis", axis_json(w.outer_axis)},
                      {"inner_axis", axis_json(w.inner_axis)}});
  }
  return {{"name", r.name},
          {"summary", r.summary},
          {"total_mass_kg", r.total_mass_kg()},
          {"wheel_base_m", r.wheel_base_m},
          {"track_width_m", r.track_width_m},
          {"planetary",
           {{"present", r.planetary.present},
            {"sun_teeth", r.planetary.sun_teeth},
            {"planet_teeth", r.planetary.planet_teeth},
            {"ring_teeth", r.planetary.ring_teeth}}},
          {"wheels", wheels},
          {"assumptions", r.assumptions}};
}

}  // namespace

const char* cmd_robot_summary() {
  return "load, validate and print a robot description";
}

int cmd_robot(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out << "usage: wheg robot [--robot FILE|NAME]\n"
               "Validates the robot description (default: the compiled-in wheg5-paper) and\n"
               "prints it as one JSON object, with derived values (wheel centres, belt ratios).\n";
    return kExitOk;
  }
  const std::string spec = ctx.args.text_or("robot", "");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, "robot", s.error());
  auto robot = load_robot(ctx.paths, spec);
  if (!robot) return report_bad_input(ctx, "robot", robot.error());
  ctx.out << robot_json(*robot).dump(2) << "\n";
  return kExitOk;
}

}  // namespace wheg::app
