// `wheg kin`: the robot maths of Section II on the command line (one JSON object out).
// Wheel-plane frame of wheel 0: origin at the wheel centre D, x rearward, y up, angles
// counter-clockwise (docs/kinematics.md).

#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <string_view>

#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/leg_wheel_geometry.hpp>
#include <wheg/robot/statics.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

using nlohmann::json;

constexpr const char* kCommand = "kin";

constexpr const char* kUsage =
    "usage: wheg kin <sub> [flags]   (wheg kin <sub> --help for its flags)\n"
    "Section II of the paper for wheel 0 of a robot (default: the compiled-in wheg5-paper).\n"
    "Frame: origin at the wheel centre D, x rearward, y up, angles counter-clockwise\n"
    "(a positive hub angle rolls forward); offset = inner - outer hub angle.\n\n"
    "subs:\n"
    "  geometry  eqs. 1-2 / Table II for an n-arc wheel, in units of the radius\n"
    "  range     the four-bar's working range, rolling offset and height range\n"
    "  fk        joints of every arc for hub angles\n"
    "  ik        hub angles that put arc 0's tip centre at (x, y)\n"
    "  height    X, R and the offset trajectory for a wheel-centre height\n"
    "  torque    quasi-static hub and shaft torques for a force on the tip\n";

json point(kin::Vec2 p) {
  return json::array({p.x, p.y});
}

json range_json(const kin::WorkingRange& w) {
  return {{"reach_min_m", w.reach_min_m},
          {"reach_max_m", w.reach_max_m},
          {"offset_at_reach_min_rad", w.offset_at_reach_min_rad},
          {"offset_at_reach_max_rad", w.offset_at_reach_max_rad}};
}

// The sub's own help, or nullptr for an unknown sub.
const char* sub_help(std::string_view sub) {
  if (sub == "geometry") {
    return "usage: wheg kin geometry --arcs N [--radius R]\n"
           "Eqs. 1-2 for N >= 2 arcs of a wheel of radius R (default 1): arc_length, step_length,\n"
           "h_min (standing between two tips) and h_max (on one tip), in the unit of R.\n";
  }
  if (sub == "range") {
    return "usage: wheg kin range [--robot FILE|NAME]\n"
           "The tip-centre reach over which the hub offset falls strictly (the working range),\n"
           "the offsets at its ends, the rolling offset (|DP| = DA) and the height range.\n";
  }
  if (sub == "fk") {
    return "usage: wheg kin fk --offset RAD [--outer RAD] [--robot FILE|NAME]\n"
           "Joints A, B, C, P [m] of every arc with the outer hub at --outer (default 0) and\n"
           "the inner hub (planet carrier) at outer + offset, and the tip-centre reach.\n";
  }
  if (sub == "ik") {
    return "usage: wheg kin ik --x M --y M [--robot FILE|NAME]\n"
           "Hub angles that put arc 0's tip centre at (x, y) [m]; e.g. --x 0 --y -0.09 is\n"
           "straight below the wheel centre.\n";
  }
  if (sub == "height") {
    return "usage: wheg kin height --height M [--samples N] [--robot FILE|NAME]\n"
           "For the wheel centre at height M above the ground (tip centre h - r_tip below D when\n"
           "straight below): X (offset at the stance ends), offset_below (tip straight below),\n"
           "R = X - offset_below (negative: the offset falls as the tip moves out), and N\n"
           "(default 21, >= 2) samples of the offset across the stance +/- pi/n_arcs.\n";
  }
  if (sub == "torque") {
    return "usage: wheg kin torque --x M --y M --fx N --fy N [--robot FILE|NAME]\n"
           "Quasi-static torques [N m] that the force (fx, fy) on the tip centre at (x, y)\n"
           "exerts on the outer hub and inner hub (counter-clockwise positive; the motors\n"
           "supply the negative), the link tension [N] (positive pulling), the same through\n"
           "the planetary stage (outer shaft, sun shaft) and the moment of the force about D.\n";
  }
  return nullptr;
}

Expected<WheelModule> wheel_zero(CommandContext& ctx, RobotDescription* robot_out) {
  const std::string spec = ctx.args.text_or("robot", "");
  if (auto s = ctx.args.finish(); !s) return s.error();
  auto robot = load_robot(ctx.paths, spec);
  if (!robot) return robot.error();
  if (robot_out != nullptr) *robot_out = *robot;
  return robot->wheels[0];
}

int run_geometry(CommandContext& ctx) {
  if (!ctx.args.present("arcs")) return report_bad_input(ctx, kCommand, {"is required", "--arcs"});
  auto arcs = ctx.args.integer_or("arcs", 0, 2, 1000);
  if (!arcs) return report_bad_input(ctx, kCommand, arcs.error());
  auto radius = ctx.args.number_or("radius", 1.0, Range::positive());
  if (!radius) return report_bad_input(ctx, kCommand, radius.error());
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, kCommand, s.error());
  const auto g = kin::leg_wheel_geometry(static_cast<int>(*arcs), *radius);
  ctx.out << json{{"arcs", *arcs},
                  {"radius", *radius},
                  {"arc_length", g.arc_length},
                  {"step_length", g.step_length},
                  {"h_min", g.h_min},
                  {"h_max", g.h_max}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

int run_range(CommandContext& ctx) {
  RobotDescription robot;
  auto wheel = wheel_zero(ctx, &robot);
  if (!wheel) return report_bad_input(ctx, kCommand, wheel.error());
  const auto& fb = wheel->four_bar;
  const auto h = kin::height_range(fb, wheel->n_arcs);
  ctx.out << json{{"robot", robot.name},
                  {"wheel", wheel->name},
                  {"n_arcs", wheel->n_arcs},
                  {"working_range", range_json(kin::working_range(fb))},
                  {"rolling_offset_rad", kin::rolling_offset_rad(fb)},
                  {"height_range_m", json::array({h.min_m, h.max_m})}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

int run_fk(CommandContext& ctx) {
  auto offset = ctx.args.number("offset", Range::any());
  if (!offset) return report_bad_input(ctx, kCommand, offset.error());
  auto outer = ctx.args.number_or("outer", 0.0, Range::any());
  if (!outer) return report_bad_input(ctx, kCommand, outer.error());
  RobotDescription robot;
  auto wheel = wheel_zero(ctx, &robot);
  if (!wheel) return report_bad_input(ctx, kCommand, wheel.error());
  const kin::HubAngles hubs{*outer, *outer + *offset};
  json arcs = json::array();
  double reach_m = 0.0;
  for (int k = 0; k < wheel->n_arcs; ++k) {
    auto j = kin::arc_fk(wheel->four_bar, wheel->n_arcs, k, hubs);
    if (!j) return report_bad_input(ctx, kCommand, {j.error().message, "--offset"});
    if (k == 0) reach_m = std::hypot(j->P.x, j->P.y);
    arcs.push_back({{"arc", k},
                    {"A_m", point(j->A)},
                    {"B_m", point(j->B)},
                    {"C_m", point(j->C)},
                    {"P_m", point(j->P)}});
  }
  ctx.out << json{{"robot", robot.name},
                  {"wheel", wheel->name},
                  {"outer_rad", hubs.outer_rad},
                  {"inner_rad", hubs.inner_rad},
                  {"offset_rad", *offset},
                  {"reach_m", reach_m},
                  {"arcs", arcs}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

int run_ik(CommandContext& ctx) {
  auto x = ctx.args.number("x", Range::any());
  if (!x) return report_bad_input(ctx, kCommand, x.error());
  auto y = ctx.args.number("y", Range::any());
  if (!y) return report_bad_input(ctx, kCommand, y.error());
  RobotDescription robot;
  auto wheel = wheel_zero(ctx, &robot);
  if (!wheel) return report_bad_input(ctx, kCommand, wheel.error());
  auto hubs = kin::arc_ik(wheel->four_bar, kin::Vec2{*x, *y});
  if (!hubs) return report_bad_input(ctx, kCommand, {hubs.error().message, "--x/--y"});
  ctx.out << json{{"robot", robot.name},
                  {"wheel", wheel->name},
                  {"tip_m", json::array({*x, *y})},
                  {"reach_m", std::hypot(*x, *y)},
                  {"outer_rad", hubs->outer_rad},
                  {"inner_rad", hubs->inner_rad},
                  {"offset_rad", hubs->offset_rad()}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

int run_height(CommandContext& ctx) {
  auto h = ctx.args.number("height", Range::positive());
  if (!h) return report_bad_input(ctx, kCommand, h.error());
  auto samples = ctx.args.integer_or("samples", 21, 2, 100001);
  if (!samples) return report_bad_input(ctx, kCommand, samples.error());
  RobotDescription robot;
  auto wheel = wheel_zero(ctx, &robot);
  if (!wheel) return report_bad_input(ctx, kCommand, wheel.error());
  const auto& fb = wheel->four_bar;
  auto x = kin::extension_for_height(fb, wheel->n_arcs, *h);
  if (!x) return report_bad_input(ctx, kCommand, {x.error().message, "--height"});
  auto traj = kin::offset_trajectory(fb, wheel->n_arcs, *h, static_cast<int>(*samples));
  if (!traj) return report_bad_input(ctx, kCommand, {traj.error().message, "--height"});
  json trajectory = json::array();
  for (const auto& s : *traj) {
    trajectory.push_back({{"tip_angle_rad", s.tip_angle_rad},
                          {"tip_m", point(s.tip_m)},
                          {"outer_rad", s.hubs.outer_rad},
                          {"inner_rad", s.hubs.inner_rad},
                          {"offset_rad", s.hubs.offset_rad()}});
  }
  const auto range = kin::height_range(fb, wheel->n_arcs);
  ctx.out << json{{"robot", robot.name},
                  {"wheel", wheel->name},
                  {"n_arcs", wheel->n_arcs},
                  {"height_m", x->height_m},
                  {"stance_half_angle_rad", x->stance_half_angle_rad},
                  {"offset_at_max_extension_rad", x->offset_at_max_extension_rad},
                  {"offset_below_rad", x->offset_below_rad},
                  {"amplitude_rad", x->amplitude_rad},
                  {"height_range_m", json::array({range.min_m, range.max_m})},
                  {"trajectory", trajectory}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

int run_torque(CommandContext& ctx) {
  double v[4] = {};
  const char* names[4] = {"x", "y", "fx", "fy"};
  for (int i = 0; i < 4; ++i) {
    auto n = ctx.args.number(names[i], Range::any());
    if (!n) return report_bad_input(ctx, kCommand, n.error());
    v[i] = *n;
  }
  RobotDescription robot;
  auto wheel = wheel_zero(ctx, &robot);
  if (!wheel) return report_bad_input(ctx, kCommand, wheel.error());
  const kin::Vec2 tip{v[0], v[1]};
  const kin::Vec2 force{v[2], v[3]};
  auto t = kin::hub_torques(wheel->four_bar, tip, force);
  if (!t) return report_bad_input(ctx, kCommand, {t.error().message, "--x/--y"});
  const auto shafts = kin::through_planetary(*t, robot.planetary);
  ctx.out << json{{"robot", robot.name},
                  {"wheel", wheel->name},
                  {"tip_m", point(tip)},
                  {"force_n", point(force)},
                  {"link_tension_n", t->link_tension_n},
                  {"outer_hub_nm", t->outer_nm},
                  {"inner_hub_nm", t->inner_nm},
                  {"planetary", robot.planetary.present},
                  {"outer_shaft_nm", shafts.outer_nm},
                  {"sun_shaft_nm", shafts.inner_nm},
                  {"moment_about_D_nm", tip.x * force.y - tip.y * force.x}}
                 .dump(2)
          << "\n";
  return kExitOk;
}

}  // namespace

const char* cmd_kin_summary() {
  return "leg-wheel geometry, four-bar FK/IK, height extension and hub torques";
}

int cmd_kin(CommandContext& ctx) {
  const auto& pos = ctx.args.positional();
  if (pos.empty()) {
    if (ctx.args.wants_help()) {
      ctx.out << kUsage;
      return kExitOk;
    }
    ctx.err << kUsage;
    return kExitBadInput;
  }
  const std::string_view sub = pos[0];
  const char* help = sub_help(sub);
  if (help == nullptr) {
    return report_bad_input(ctx, kCommand,
                            {"unknown sub \"" + std::string(sub) +
                                 "\" (one of geometry, range, fk, ik, height, torque)",
                             ""});
  }
  if (pos.size() > 1) {
    return report_bad_input(ctx, kCommand,
                            {"unexpected argument \"" + pos[1] + "\" (see --help)", ""});
  }
  if (ctx.args.wants_help()) {
    ctx.out << help;
    return kExitOk;
  }
  if (sub == "geometry") return run_geometry(ctx);
  if (sub == "range") return run_range(ctx);
  if (sub == "fk") return run_fk(ctx);
  if (sub == "ik") return run_ik(ctx);
  if (sub == "height") return run_height(ctx);
  return run_torque(ctx);
}

}  // namespace wheg::app
