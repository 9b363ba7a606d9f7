// `wheg robot`: load and validate a robot description, print it as JSON.

#include <nlohmann/json.hpp>
#include <ostream>

#include <wheg/robot/robot_json.hpp>

#include "command.hpp"

namespace wheg::app {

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
  ctx.out << robot_to_json(*robot).dump(2) << "\n";
  return kExitOk;
}

}  // namespace wheg::app
