// `wheg sim`: run a scene headless with the built-in constant-rate drive (not a plugin) and
// print a JSON summary.

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/rotation.hpp>
#include <wheg/engine/constant_drive.hpp>
#include <wheg/engine/run_stats.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_backend.hpp>
#include <wheg/robot/height_extension.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

constexpr double kPeriod_s = 0.02;  // the paper's 50 Hz command rate
constexpr double kSettle_s = 0.5;   // motors hold still first; not in the statistics

double yaw_deg(const std::array<double, 4>& q) {
  return 180.0 / std::numbers::pi * math::yaw_rad(q);
}

}  // namespace

const char* cmd_sim_summary() {
  return "run a scene headless with a constant-rate drive, print a JSON summary";
}

int cmd_sim(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out
        << "usage: wheg sim [--scene NAME|FILE] [--robot FILE|NAME]\n"
           "                [--fidelity articulated|reduced] [--axle automatic|hinge|bushing]\n"
           "                [--duration S] [--v M_S] [--w RAD_S] [--h M]\n"
           "                [--mode legged|rolling] [--seed N]\n"
           "Simulates the scene (default flat; names are in assets/scenes/, see\n"
           "docs/scenes.md) as fast as the CPU allows. Every wheel turns at v / h with a fixed\n"
           "hub offset (legged: a tip straight below at height h; rolling: arcs collapsed),\n"
           "commands at 50 Hz, physics at the scene's step. After a 0.5 s settle it drives\n"
           "for --duration seconds (default 10) and prints final pose, mean wheel-centre\n"
           "height, mean speed, loop and axle errors and the real-time factor as JSON.\n"
           "Defaults: --v 0.15 --w 0 --h 0.1 --mode legged --seed 1, fidelity and axle\n"
           "from the scene. Exit 1 when the physics fails (the error names time and body).\n";
    return kExitOk;
  }
  const std::string scene_spec = ctx.args.text_or("scene", "flat");
  const std::string robot_spec = ctx.args.text_or("robot", "");
  const auto fidelity_text = ctx.args.text("fidelity");
  const auto axle_text = ctx.args.text("axle");
  const std::string mode_text = ctx.args.text_or("mode", "legged");
  auto duration = ctx.args.number_or("duration", 10.0, {0.0, 3600.0, true, false});
  auto v = ctx.args.number_or("v", 0.15, Range::closed(-2.0, 2.0));
  auto w = ctx.args.number_or("w", 0.0, Range::closed(-5.0, 5.0));
  auto h = ctx.args.number_or("h", 0.10, {0.0, 1.0, true, false});
  auto seed = ctx.args.integer_or("seed", 1, 0, 1'000'000'000'000LL);
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, "sim", s.error());
  for (const Expected<double>* x : {&duration, &v, &w, &h}) {
    if (!*x) return report_bad_input(ctx, "sim", x->error());
  }
  if (!seed) return report_bad_input(ctx, "sim", seed.error());
  const auto mode = parse_wheel_mode(mode_text);
  if (!mode) return report_bad_input(ctx, "sim", Error{"must be legged or rolling", "--mode"});

  auto robot = load_robot(ctx.paths, robot_spec);
  if (!robot) return report_bad_input(ctx, "sim", robot.error());
  auto scene = engine::load_scene_spec(ctx.paths.asset_dir, scene_spec);
  if (!scene) {
    return report_bad_input(ctx, "sim",
                            Error{scene.error().message, "--scene " + scene.error().field});
  }
  engine::SimOptions options;
  options.world.seed = static_cast<std::uint64_t>(*seed);
  options.world.fidelity = scene->fidelity.value_or(engine::Fidelity::articulated);
  if (fidelity_text) {
    const auto f = engine::parse_fidelity(*fidelity_text);
    if (!f) {
      return report_bad_input(ctx, "sim", Error{"must be articulated or reduced", "--fidelity"});
    }
    options.world.fidelity = *f;
  }
  if (axle_text) {
    const auto axle = engine::parse_axle_model(*axle_text);
    if (!axle) {
      return report_bad_input(ctx, "sim", Error{"must be automatic, hinge or bushing", "--axle"});
    }
    scene.value().physics.axle = *axle;
  }
  // Start with the arcs where the drive will hold them.
  engine::RobotStart start = scene->start;
  if (*mode == WheelMode::legged) {
    const auto& module = robot->wheels[0];
    const auto range = kin::height_range(module.four_bar, module.n_arcs);
    if (!(*h >= range.min_m && *h <= range.max_m)) {
      return report_bad_input(ctx, "sim",
                              Error{"must be in [" + std::to_string(range.min_m) + ", " +
                                        std::to_string(range.max_m) + "] m for legged",
                                    "--h"});
    }
    start.height_m = *h;
  } else {
    start.height_m.reset();
  }
  options.world.start = start;

  engine::SimBackend backend(*robot, *scene, options);
  engine::ConstantDrive drive(*robot);
  ControlLoop loop(backend, drive, kPeriod_s);
  const DriveCommand command{*v, *w, *h, *mode};
  nlohmann::json out = {
      {"scene", scene->name},
      {"robot", robot->name},
      {"fidelity", engine::to_string(options.world.fidelity)},
      {"seed", *seed},
      {"step_s", scene->physics.step_s},
      {"command", {{"v_m_s", *v}, {"w_rad_s", *w}, {"h_m", *h}, {"mode", mode_text}}}};
  if (auto s = loop.start(options.world.seed); !s) {
    return report_bad_input(ctx, "sim", s.error());
  }
  const auto settle = static_cast<int>(std::lround(kSettle_s / kPeriod_s));
  const auto ticks = static_cast<int>(std::lround(*duration / kPeriod_s));
  DriveCommand hold = command;
  hold.v_m_s = 0.0;
  hold.w_rad_s = 0.0;
  double loop_error = 0.0;
  double axle_error = 0.0;
  Status status;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < settle + ticks && status.ok(); ++i) {
    status = loop.tick(i < settle ? hold : command);
    if (status.ok() && i >= settle) {
      loop_error = std::max(loop_error, backend.world()->loop_error_m());
      axle_error = std::max(axle_error, backend.world()->axle_error_m());
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const engine::World& world = *backend.world();
  out["axle"] = engine::to_string(world.scene().physics.axle);  // as resolved by the world
  const auto stats = engine::run_stats(backend.pose_trace(), world.static_geometry(),
                                       robot->wheels[0].p_body_wheel_m[2], kSettle_s);
  const auto pose = world.chassis_pose();
  out["simulated_s"] = world.time_s();
  out["wall_s"] = wall;
  out["real_time_factor"] = wall > 0.0 ? world.time_s() / wall : 0.0;
  out["final_pose"] = {{"p_world_m", pose.p_world_body_m},
                       {"q_world", pose.q_world_body},
                       {"yaw_deg", yaw_deg(pose.q_world_body)}};
  out["height_mean_m"] = stats.height_mean_m;
  out["height_sd_m"] = stats.height_sd_m;
  out["speed_mean_m_s"] = stats.speed_mean_m_s;
  out["lateral_m"] = stats.lateral_m;
  out["loop_error_max_m"] = loop_error;
  out["axle_error_max_m"] = axle_error;
  if (!status.ok()) out["error"] = status.error().describe();
  ctx.out << out.dump(2) << "\n";
  if (!status.ok()) {
    ctx.err << "wheg sim: " << status.error().describe() << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace wheg::app
