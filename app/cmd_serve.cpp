// `wheg serve`: the interactive simulation (or the real robot, --backend odrive) behind the
// websocket API and the page.

#include <pthread.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>

#include <wheg/controllers/host.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_session.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_session.hpp>
#include <wheg/net/protocol.hpp>
#include <wheg/net/request_guard.hpp>
#include <wheg/net/server.hpp>
#include <wheg/net/token.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

namespace hw = wheg::hardware;

constexpr const char* kUsage =
    "usage: wheg serve [--backend sim|odrive] [--robot FILE|NAME] [--controller NAME]\n"
    "                  [--params k=v,...] [--seed N] [--bind ADDR] [--port N]\n"
    "                  [--token-file PATH | --token T | --no-token]\n"
    "                  [--web DIR] [--data DIR] [--lease S] [--allow-host NAME]...\n"
    "                  [--allow-origin URL]...\n"
    "  sim (default):  [--scene FILE|NAME] [--fidelity articulated|reduced] [--rate X]\n"
    "  odrive:         --can slcan:PATH|socketcan:IFACE [--firmware 0.5|0.6] [--rt PRIO]\n"
    "                  [--heartbeat-timeout S]\n"
    "Steps the simulated robot and serves the telemetry page and the websocket API\n"
    "(docs/api.md) on one port. Defaults: the compiled-in robot on flat ground with the\n"
    "kuramoto CPG, 127.0.0.1:8080, real time (--rate 1; 0 runs as fast as possible).\n"
    "--backend odrive drives the real robot's eight ODrive axes over CAN instead, at 50 Hz\n"
    "(docs/hardware.md): any fault idles every axis; `sim reset` clears it and re-activates;\n"
    "scenes, obstacles and recordings are not available; --rt PRIO runs the loop SCHED_FIFO;\n"
    "--heartbeat-timeout S (default 0.3, 0.15..5) is how long an axis may go unheard.\n"
    "A token guards the API and the recordings: a random one is made at start and printed\n"
    "in the page's URL, unless --token-file PATH (mode 600), the WHEG_TOKEN environment\n"
    "variable or --token T (visible to other local users in /proc) gives one. --no-token\n"
    "turns it off (not with --backend odrive nor a bind beyond loopback). Recordings go to\n"
    "--data (default ./wheg-data). SIGINT or SIGTERM stop it cleanly (odrive: axes IDLE).\n"
    "--lease S (default 5, 0.5..600): control is released when its holder sends nothing\n"
    "for S seconds. Only Host names localhost, loopback addresses and the --bind address\n"
    "are served, and websockets only from the server's own page: --allow-host NAME and\n"
    "--allow-origin http[s]://HOST[:PORT] (repeatable) widen that (docs/security.md).\n";

// The plugin registry as the controller catalog of a session on `robot`.
ControllerCatalog make_catalog(std::shared_ptr<const controllers::Registry> registry,
                               const RobotDescription& robot) {
  ControllerCatalog catalog;
  for (const auto& plugin : registry->plugins()) {
    catalog.available.push_back(static_cast<const ControllerInfo&>(plugin));
  }
  catalog.create = [registry, robot](const std::string& name, const ControllerParams& params) {
    return registry->create(name, robot, params);
  };
  return catalog;
}

// The allow lists must parse; each entry, and a bind beyond loopback, opens the server to
// more than this machine's own pages, so each is announced.
Status check_access_flags(const net::ServerConfig& config) {
  for (const auto& host : config.allowed_hosts) {
    if (auto name = net::normalize_allowed_host(host); !name) return name.error();
  }
  for (const auto& origin : config.allowed_origins) {
    if (auto o = net::normalize_allowed_origin(origin); !o) return o.error();
  }
  return {};
}

bool is_loopback_bind(const std::string& bind) {
  return bind == "::1" || bind.rfind("127.", 0) == 0;
}

// Where the token comes from: at most one flag; else WHEG_TOKEN; else a fresh random one.
struct TokenChoice {
  std::string token;  // empty: --no-token
  bool generated = false;
  bool from_argv = false;
};

Expected<TokenChoice> choose_token(Args& args, const char* env_token, bool odrive,
                                   const std::string& bind) {
  const auto flag = args.text("token");
  const auto file = args.text("token-file");
  const bool none = args.present("no-token");
  if (int{flag.has_value()} + int{file.has_value()} + int{none} > 1) {
    return Error{"give one of --token-file, --token, --no-token", "--token"};
  }
  if (none) {
    if (odrive) {
      return Error{"refused with --backend odrive: the real robot always needs a token",
                   "--no-token"};
    }
    if (!is_loopback_bind(bind)) {
      return Error{"refused with --bind " + bind + ": beyond loopback a token is required",
                   "--no-token"};
    }
    return TokenChoice{};
  }
  TokenChoice choice;
  if (file) {
    auto token = net::read_token_file(*file);
    if (!token) return token.error();
    choice.token = std::move(token).value();
  } else if (flag) {
    choice.token = *flag;
    choice.from_argv = true;
  } else if (env_token != nullptr && *env_token != '\0') {
    choice.token = env_token;
  } else {
    auto token = net::generate_token();
    if (!token) return token.error();
    choice.token = std::move(token).value();
    choice.generated = true;
  }
  if (choice.token.empty()) return Error{"an empty token guards nothing", "--token"};
  if (choice.token.size() > net::kMaxTokenChars) {
    return Error{"a token is at most " + std::to_string(net::kMaxTokenChars) + " bytes", "--token"};
  }
  return choice;
}

void warn_about_token(CommandContext& ctx, const TokenChoice& choice) {
  if (choice.token.empty()) {
    ctx.err << "wheg serve: WARNING: --no-token: every local user and program may watch, "
               "drive and download recordings\n";
  } else if (choice.from_argv) {
    ctx.err << "wheg serve: note: --token is visible to other local users in "
               "/proc/<pid>/cmdline; prefer --token-file or WHEG_TOKEN\n";
  }
}

// The token as a query value: unreserved characters kept, the rest percent-encoded.
std::string url_encode(const std::string& text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

void warn_about_access(CommandContext& ctx, const net::ServerConfig& config) {
  for (const auto& host : config.allowed_hosts) {
    ctx.err << "wheg serve: WARNING: --allow-host " << host
            << ": requests naming this host are served (check that it is yours)\n";
  }
  for (const auto& origin : config.allowed_origins) {
    ctx.err << "wheg serve: WARNING: --allow-origin " << origin
            << ": pages of this origin may open the API and take control\n";
  }
  const std::string& bind = config.bind_address;
  if (!is_loopback_bind(bind)) {
    ctx.err << "wheg serve: WARNING: --bind " << bind
            << " is reachable from the network, with no TLS (docs/security.md)\n";
  }
}

// What both backends share: the flags of the server and of the controller.
struct Common {
  RobotDescription robot;
  std::string controller;
  ControllerParams params;
  std::uint64_t seed = 1;
  net::ServerConfig server;
  std::shared_ptr<const controllers::Registry> registry;
};

// A running session of either kind, as the server and the shutdown need it.
struct Running {
  Session* session = nullptr;
  std::function<void()> stop;
};

// Serves `running` until SIGINT or SIGTERM (blocked by the caller before any thread began).
int serve_until_signal(CommandContext& ctx, Running running, net::ServerConfig server_config,
                       const sigset_t& stop_signals) {
  if (!std::filesystem::is_regular_file(server_config.web_root / "index.html")) {
    ctx.err << "wheg serve: no page at " << server_config.web_root.string()
            << " (build it with ./dev run); the API works without it\n";
  }
  server_config.log = [&ctx](std::string_view line) { ctx.err << "wheg serve: " << line << "\n"; };
  warn_about_access(ctx, server_config);
  net::Server server(*running.session, server_config);
  auto bound = server.start();
  if (!bound) {
    running.stop();
    return report_bad_input(ctx, "serve", bound.error());
  }
  const std::string host = server_config.bind_address.find(':') != std::string::npos
                               ? "[" + server_config.bind_address + "]"
                               : server_config.bind_address;
  const auto status = running.session->status();
  const std::string query =
      server_config.token.empty() ? "" : "?token=" + url_encode(server_config.token);
  ctx.out << "wheg serve: http://" << host << ":" << *bound << "/" << query << "  (robot "
          << status.robot << ", scene " << status.scene << ", controller " << status.controller
          << ")" << std::endl;

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  ctx.out << "wheg serve: " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping"
          << std::endl;
  server.stop();
  running.stop();
  ctx.out << "wheg serve: stopped" << std::endl;
  return kExitOk;
}

int serve_odrive(CommandContext& ctx, Common common, const std::string& can_text,
                 const std::string& firmware_text, int rt_priority, double heartbeat_timeout_s,
                 const sigset_t& stop_signals) {
  auto spec = hw::parse_bus_spec(can_text);
  if (!spec) return report_bad_input(ctx, "serve", Error{spec.error().describe(), "--can"});
  if (spec->create_pty) {
    return report_bad_input(
        ctx, "serve", Error{"slcan:pty is the emulator's; give the path it printed", "--can"});
  }
  auto fw = hw::cansimple::parse_firmware(firmware_text);
  if (!fw) return report_bad_input(ctx, "serve", Error{fw.error().message, "--firmware"});
  auto bus = hw::open_bus(*spec, hw::BusOpenOptions{});
  if (!bus) return report_bad_input(ctx, "serve", Error{bus.error().describe(), "--can"});
  hw::SteadyClock clock;

  hw::HardwareSessionConfig config;
  config.robot = std::move(common.robot);
  config.bus_name = bus.value()->describe();
  config.session.data_dir = common.server.data_root;
  config.session.controller = common.controller;
  config.session.params = std::move(common.params);
  config.session.seed = common.seed;
  config.session.initial_command.h_m = 0.10;
  config.hardware.firmware = *fw;
  config.hardware.heartbeat_timeout_s = heartbeat_timeout_s;
  config.realtime_priority = rt_priority;
  ControllerCatalog catalog = make_catalog(common.registry, config.robot);
  auto session =
      hw::make_hardware_session(std::move(config), std::move(catalog), *bus.value(), clock);
  if (!session) return report_bad_input(ctx, "serve", session.error());
  if (auto s = (*session)->start(); !s) {
    ctx.err << "wheg serve: the axes did not activate: " << s.error().describe()
            << "\nwheg serve: serving anyway, faulted; `sim reset` tries again\n";
  }
  Running running{session->get(), [&session] { (*session)->stop(); }};
  return serve_until_signal(ctx, running, common.server, stop_signals);
}

}  // namespace

const char* cmd_serve_summary() {
  return "serve the simulation (or the robot), its websocket API and the page";
}

int cmd_serve(CommandContext& ctx) {
  auto& args = ctx.args;
  if (args.wants_help()) {
    ctx.out << kUsage;
    return kExitOk;
  }
  const std::string backend = args.text_or("backend", "sim");
  const auto scene_spec = args.text("scene");
  const std::string robot_spec = args.text_or("robot", "");
  const std::string controller = args.text_or("controller", "kuramoto");
  const std::string params_text = args.text_or("params", "");
  const auto fidelity_text = args.text("fidelity");
  const auto can_text = args.text("can");
  const auto firmware_text = args.text("firmware");
  auto seed = args.integer_or("seed", 1, 0, std::numeric_limits<long long>::max());
  net::ServerConfig server_config;
  server_config.bind_address = args.text_or("bind", "127.0.0.1");
  auto port = args.integer_or("port", 8080, 0, 65535);
  const bool rate_given = args.present("rate");
  auto rate = args.number_or("rate", 1.0, Range::closed(0.0, 1000.0));
  auto rt = args.integer_or("rt", 0, 0, 99);
  const bool heartbeat_timeout_given = args.present("heartbeat-timeout");
  const hw::HardwareConfig hardware_defaults;
  auto heartbeat_timeout = args.number_or(
      "heartbeat-timeout", hardware_defaults.heartbeat_timeout_s,
      Range::closed(hw::min_heartbeat_timeout_s(hardware_defaults.heartbeat_period_s),
                    hw::kMaxHeartbeatTimeoutS));
  const bool odrive = backend == "odrive";
  auto token = choose_token(args, std::getenv("WHEG_TOKEN"), odrive, server_config.bind_address);
  auto lease = args.number_or("lease", 5.0, Range::closed(0.5, 600.0));
  server_config.allowed_hosts = args.texts("allow-host");
  server_config.allowed_origins = args.texts("allow-origin");
  server_config.web_root = args.text_or("web", WHEG_WEB_ROOT);
  const std::filesystem::path data_dir = args.text_or("data", "wheg-data");
  server_config.data_root = data_dir;
  if (auto s = args.finish(); !s) return report_bad_input(ctx, "serve", s.error());
  if (!seed) return report_bad_input(ctx, "serve", seed.error());
  if (!port) return report_bad_input(ctx, "serve", port.error());
  if (!rate) return report_bad_input(ctx, "serve", rate.error());
  if (!rt) return report_bad_input(ctx, "serve", rt.error());
  if (!heartbeat_timeout) return report_bad_input(ctx, "serve", heartbeat_timeout.error());
  if (!lease) return report_bad_input(ctx, "serve", lease.error());
  if (!token) return report_bad_input(ctx, "serve", token.error());
  server_config.token = token->token;
  warn_about_token(ctx, *token);
  server_config.control_lease =
      std::chrono::milliseconds(static_cast<long long>(std::llround(*lease * 1000.0)));
  if (auto s = check_access_flags(server_config); !s)
    return report_bad_input(ctx, "serve", s.error());
  server_config.port = static_cast<std::uint16_t>(*port);
  if (!odrive && backend != "sim") {
    return report_bad_input(ctx, "serve", Error{"must be sim or odrive", "--backend"});
  }
  // Flags of the other backend are refused rather than silently ignored.
  const std::pair<bool, const char*> misplaced[] = {
      {odrive && scene_spec.has_value(), "--scene"},
      {odrive && fidelity_text.has_value(), "--fidelity"},
      {odrive && rate_given, "--rate"},
      {!odrive && can_text.has_value(), "--can"},
      {!odrive && firmware_text.has_value(), "--firmware"},
      {!odrive && *rt != 0, "--rt"},
      {!odrive && heartbeat_timeout_given, "--heartbeat-timeout"}};
  for (const auto& [bad, flag] : misplaced) {
    if (bad) {
      return report_bad_input(
          ctx, "serve",
          Error{std::string("only with --backend ") + (odrive ? "sim" : "odrive"), flag});
    }
  }
  if (odrive && !can_text) {
    return report_bad_input(ctx, "serve",
                            Error{"is required with --backend odrive (slcan:PATH or "
                                  "socketcan:IFACE)",
                                  "--can"});
  }

  auto robot = load_robot(ctx.paths, robot_spec);
  if (!robot) return report_bad_input(ctx, "serve", robot.error());
  auto params = controllers::parse_param_list(params_text);
  if (!params) return report_bad_input(ctx, "serve", params.error());
  auto registry = std::make_shared<const controllers::Registry>(
      controllers::Registry::scan(ctx.paths.plugin_dirs));
  for (const auto& refused : registry->refused()) {
    ctx.err << "wheg serve: plugin refused: " << refused.describe() << "\n";
  }

  // Block the stop signals before any thread starts so that every thread inherits the mask
  // and only sigwait sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  if (odrive) {
    Common common{std::move(robot).value(),          controller,    std::move(params).value(),
                  static_cast<std::uint64_t>(*seed), server_config, registry};
    return serve_odrive(ctx, std::move(common), *can_text, firmware_text.value_or("0.5"), *rt,
                        *heartbeat_timeout, stop_signals);
  }

  const std::string scene_name = scene_spec.value_or("flat");
  auto scene = engine::load_scene_spec(ctx.paths.asset_dir, scene_name);
  if (!scene && scene_name == "flat") {  // no assets at hand: the built-in flat ground
    engine::Scene flat;
    flat.name = "flat";
    scene = flat;
  }
  if (!scene) return report_bad_input(ctx, "serve", scene.error());
  std::optional<engine::Fidelity> fidelity;
  if (fidelity_text) {
    fidelity = engine::parse_fidelity(*fidelity_text);
    if (!fidelity) {
      return report_bad_input(ctx, "serve", Error{"must be articulated or reduced", "--fidelity"});
    }
  }
  engine::SimSessionConfig config;
  config.robot = std::move(robot).value();
  config.scene = std::move(scene).value();
  config.asset_dir = ctx.paths.asset_dir;
  config.session.data_dir = data_dir;
  config.session.controller = controller;
  config.session.params = std::move(params).value();
  config.fidelity = fidelity;
  config.session.rate = *rate;
  config.session.seed = static_cast<std::uint64_t>(*seed);
  config.session.initial_command.h_m = 0.10;
  ControllerCatalog catalog = make_catalog(registry, config.robot);
  auto session = engine::make_sim_session(std::move(config), std::move(catalog));
  if (!session) return report_bad_input(ctx, "serve", session.error());
  (*session)->start();
  Running running{session->get(), [&session] { (*session)->stop(); }};
  return serve_until_signal(ctx, running, server_config, stop_signals);
}

}  // namespace wheg::app
