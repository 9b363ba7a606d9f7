// `wheg serve`: the interactive simulation behind the websocket API and the page.

#include <pthread.h>

#include <csignal>
#include <iostream>
#include <limits>

#include <wheg/controllers/host.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_session.hpp>
#include <wheg/net/server.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

constexpr const char* kUsage =
    "usage: wheg serve [--scene FILE|NAME] [--robot FILE|NAME] [--controller NAME]\n"
    "                  [--params k=v,...] [--fidelity articulated|reduced] [--seed N]\n"
    "                  [--bind ADDR] [--port N] [--rate X] [--token T]\n"
    "                  [--web DIR] [--data DIR]\n"
    "Steps the simulated robot and serves the telemetry page and the websocket API\n"
    "(docs/api.md) on one port. Defaults: the compiled-in robot on flat ground with the\n"
    "kuramoto CPG, 127.0.0.1:8080, real time (--rate 1; 0 runs as fast as possible).\n"
    "--token T: only clients that present T may take control. Recordings go to --data\n"
    "(default ./wheg-data). SIGINT or SIGTERM stop it cleanly.\n";

engine::ControllerCatalog make_catalog(std::shared_ptr<const controllers::Registry> registry) {
  engine::ControllerCatalog catalog;
  for (const auto& plugin : registry->plugins()) {
    ControllerInfo info{plugin.name, plugin.description, {}};
    for (const auto& p : plugin.params) {
      info.params.push_back(
          {p.name, p.unit, p.description, p.default_value, p.min_value, p.max_value});
    }
    catalog.available.push_back(std::move(info));
  }
  catalog.create = [registry](const std::string& name, const engine::ControllerParams& params,
                              const RobotDescription& robot) {
    return registry->create(name, robot, params);
  };
  return catalog;
}

}  // namespace

const char* cmd_serve_summary() {
  return "serve the simulation, its websocket API and the page";
}

int cmd_serve(CommandContext& ctx) {
  auto& args = ctx.args;
  if (args.wants_help()) {
    ctx.out << kUsage;
    return kExitOk;
  }
  const std::string scene_spec = args.text_or("scene", "flat");
  const std::string robot_spec = args.text_or("robot", "");
  const std::string controller = args.text_or("controller", "kuramoto");
  const std::string params_text = args.text_or("params", "");
  const std::string fidelity_text = args.text_or("fidelity", "");
  auto seed = args.integer_or("seed", 1, 0, std::numeric_limits<long long>::max());
  net::ServerConfig server_config;
  server_config.bind_address = args.text_or("bind", "127.0.0.1");
  auto port = args.integer_or("port", 8080, 0, 65535);
  auto rate = args.number_or("rate", 1.0, Range::closed(0.0, 1000.0));
  server_config.token = args.text_or("token", "");
  server_config.web_root = args.text_or("web", WHEG_WEB_ROOT);
  const std::filesystem::path data_dir = args.text_or("data", "wheg-data");
  if (auto s = args.finish(); !s) return report_bad_input(ctx, "serve", s.error());
  if (!seed) return report_bad_input(ctx, "serve", seed.error());
  if (!port) return report_bad_input(ctx, "serve", port.error());
  if (!rate) return report_bad_input(ctx, "serve", rate.error());
  server_config.port = static_cast<std::uint16_t>(*port);

  auto robot = load_robot(ctx.paths, robot_spec);
  if (!robot) return report_bad_input(ctx, "serve", robot.error());
  auto scene = engine::load_scene_spec(ctx.paths.asset_dir, scene_spec);
  if (!scene && scene_spec == "flat") {  // no assets at hand: the built-in flat ground
    engine::Scene flat;
    flat.name = "flat";
    scene = flat;
  }
  if (!scene) return report_bad_input(ctx, "serve", scene.error());
  auto params = controllers::parse_param_list(params_text);
  if (!params) return report_bad_input(ctx, "serve", params.error());
  std::optional<engine::Fidelity> fidelity;
  if (!fidelity_text.empty()) {
    fidelity = engine::parse_fidelity(fidelity_text);
    if (!fidelity) {
      return report_bad_input(ctx, "serve", Error{"must be articulated or reduced", "--fidelity"});
    }
  }

  auto registry = std::make_shared<const controllers::Registry>(
      controllers::Registry::scan(ctx.paths.plugin_dirs));
  for (const auto& refused : registry->refused()) {
    ctx.err << "wheg serve: plugin refused: " << refused.describe() << "\n";
  }
  engine::SimSessionConfig config;
  config.robot = std::move(robot).value();
  config.scene = std::move(scene).value();
  config.asset_dir = ctx.paths.asset_dir;
  config.data_dir = data_dir;
  config.controller = controller;
  config.params = std::move(params).value();
  config.fidelity = fidelity;
  config.rate = *rate;
  config.seed = static_cast<std::uint64_t>(*seed);
  config.initial_command.h_m = 0.10;
  auto session = engine::SimSession::create(std::move(config), make_catalog(registry));
  if (!session) return report_bad_input(ctx, "serve", session.error());

  // Block the stop signals before any thread starts so that every thread inherits the mask
  // and only sigwait below sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  if (!std::filesystem::is_regular_file(server_config.web_root / "index.html")) {
    ctx.err << "wheg serve: no page at " << server_config.web_root.string()
            << " (build it with ./dev run); the API works without it\n";
  }
  server_config.log = [&ctx](std::string_view line) { ctx.err << "wheg serve: " << line << "\n"; };
  (*session)->start();
  net::Server server(**session, server_config);
  auto bound = server.start();
  if (!bound) {
    (*session)->stop();
    return report_bad_input(ctx, "serve", bound.error());
  }
  const std::string host = server_config.bind_address.find(':') != std::string::npos
                               ? "[" + server_config.bind_address + "]"
                               : server_config.bind_address;
  const auto status = (*session)->status();
  ctx.out << "wheg serve: http://" << host << ":" << *bound << "/  (robot " << status.robot
          << ", scene " << status.scene << ", controller " << status.controller << ")" << std::endl;

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  ctx.out << "wheg serve: " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping"
          << std::endl;
  server.stop();
  (*session)->stop();
  ctx.out << "wheg serve: stopped" << std::endl;
  return kExitOk;
}

}  // namespace wheg::app
