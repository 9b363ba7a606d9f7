// `wheg odrive-emu`: four ODrive boards (eight axes) on a CAN bus, with fault injection, so
// that the hardware path (wheg can dump, the ODrive backend) runs with no hardware.

#include <charconv>
#include <cstdio>
#include <ostream>
#include <set>

#include <wheg/engine/scene.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/hardware/slcan.hpp>

#include "command.hpp"
#include "emu_world.hpp"
#include "stop_signals.hpp"

namespace wheg::app {
namespace {

namespace hw = wheg::hardware;
namespace cs = wheg::hardware::cansimple;

Expected<std::uint32_t> parse_number(std::string_view text, const char* flag) {
  std::uint32_t v = 0;
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  }
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, base);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    return Error{"\"" + std::string(text) + "\" is not a number (decimal or 0x hex)", flag};
  }
  return v;
}

Expected<std::uint8_t> parse_node(std::string_view text, const char* flag) {
  auto v = parse_number(text, flag);
  if (!v) return v.error();
  if (*v > cs::kNodeIdMax) {
    return Error{"node ids are 0 to 0x3F (got " + std::string(text) + ")", flag};
  }
  return static_cast<std::uint8_t>(*v);
}

// "0x0A-0x11", "10,11,12,13", "0x0A,0x0B".
Expected<std::vector<std::uint8_t>> parse_axes(std::string_view text) {
  std::vector<std::uint8_t> ids;
  std::set<std::uint8_t> seen;
  while (!text.empty()) {
    const auto comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? "" : text.substr(comma + 1);
    const auto dash = item.find('-');
    auto lo = parse_node(item.substr(0, dash), "--axes");
    if (!lo) return lo.error();
    std::uint8_t hi = *lo;
    if (dash != std::string_view::npos) {
      auto h = parse_node(item.substr(dash + 1), "--axes");
      if (!h) return h.error();
      if (*h < *lo) return Error{"a range goes up (" + std::string(item) + ")", "--axes"};
      hi = *h;
    }
    for (unsigned id = *lo; id <= hi; ++id) {
      if (!seen.insert(static_cast<std::uint8_t>(id)).second) {
        return Error{"node id " + std::to_string(id) + " given twice", "--axes"};
      }
      ids.push_back(static_cast<std::uint8_t>(id));
    }
  }
  if (ids.empty()) return Error{"needs at least one node id", "--axes"};
  return ids;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s);
  return b;
}

std::string hex2(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", v);
  return b;
}

}  // namespace

const char* cmd_odrive_emu_summary() {
  return "emulate four ODrive boards on a CAN bus (SLCAN or SocketCAN), with fault injection";
}

int cmd_odrive_emu(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out
        << "usage: wheg odrive-emu --can slcan:PATH|slcan:pty|socketcan:IFACE [--axes IDS]\n"
           "         [--firmware 0.5|0.6] [--drop-heartbeat ID[,ID..]] [--axis-error ID:CODE]\n"
           "         [--fault-after S] [--silent-after S] [--uncalibrated] [--watchdog S]\n"
           "         [--duration S] [--sim SCENE [--robot FILE|NAME]]\n"
           "Answers on the bus as ODrive boards would: per-axis state machine, heartbeats every\n"
           "100 ms and encoder estimates every 10 ms, RTR reads, errors, and a first-order motor\n"
           "that tracks Set_Input_Pos through the pos_filter and the velocity limit. It plays\n"
           "the SLCAN adapter's side of the serial link.\n"
           "  --can slcan:pty    make a pseudo-terminal and print its path for the host side\n"
           "  --axes IDS         node ids, e.g. 0x0A-0x11 (default) or 10,11; pairs are boards\n"
           "  --drop-heartbeat   stop the heartbeats of these axes (after --fault-after)\n"
           "  --axis-error ID:CODE  raise axis error bits, e.g. 0x0C:0x40 (after --fault-after)\n"
           "  --silent-after S   stop transmitting altogether after S seconds\n"
           "  --uncalibrated     closed loop needs FULL_CALIBRATION_SEQUENCE first\n"
           "  --watchdog S       idle an axis that hears nothing for S seconds (default off)\n"
           "  --duration S       exit after S seconds (default: until ^C)\n"
           "  --sim SCENE        the motors move the robot in the physics world of SCENE (a\n"
           "                     name in assets/scenes or a file; `flat` built in): encoders\n"
           "                     report the simulated hubs, and a status line on stderr gives\n"
           "                     the chassis position every second\n"
           "  --robot FILE|NAME  the robot of --sim (default: the compiled-in robot)\n";
    return kExitOk;
  }
  const auto can = ctx.args.text("can");
  const std::string axes_text = ctx.args.text_or("axes", "0x0A-0x11");
  const std::string firmware_text = ctx.args.text_or("firmware", "0.5");
  const std::string drop_text = ctx.args.text_or("drop-heartbeat", "");
  const std::string error_text = ctx.args.text_or("axis-error", "");
  auto fault_after = ctx.args.number_or("fault-after", 0.0, Range::non_negative());
  auto silent_after = ctx.args.number_or("silent-after", -1.0, Range::any());
  auto watchdog = ctx.args.number_or("watchdog", 0.0, Range::non_negative());
  auto duration = ctx.args.number_or("duration", 0.0, Range::non_negative());
  const bool uncalibrated = ctx.args.present("uncalibrated");
  const auto sim = ctx.args.text("sim");
  const std::string robot_spec = ctx.args.text_or("robot", "");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, "odrive-emu", s.error());
  for (const auto* n : {&fault_after, &silent_after, &watchdog, &duration}) {
    if (!*n) return report_bad_input(ctx, "odrive-emu", n->error());
  }
  if (!sim && !robot_spec.empty()) {
    return report_bad_input(ctx, "odrive-emu", Error{"only with --sim", "--robot"});
  }
  std::unique_ptr<EmuWorld> world;
  if (sim) {
    auto robot = load_robot(ctx.paths, robot_spec);
    if (!robot) return report_bad_input(ctx, "odrive-emu", robot.error());
    auto scene = engine::load_scene_spec(ctx.paths.asset_dir, *sim);
    if (!scene && *sim == "flat") {  // no assets at hand: the built-in flat ground
      engine::Scene flat;
      flat.name = "flat";
      scene = flat;
    }
    if (!scene) {
      return report_bad_input(ctx, "odrive-emu", Error{scene.error().describe(), "--sim"});
    }
    auto made = EmuWorld::create(std::move(robot).value(), std::move(scene).value(), std::nullopt);
    if (!made) return report_bad_input(ctx, "odrive-emu", made.error());
    world = std::move(made).value();
  }
  if (!can) return report_bad_input(ctx, "odrive-emu", Error{"is required", "--can"});
  auto spec = hw::parse_bus_spec(*can);
  if (!spec) return report_bad_input(ctx, "odrive-emu", Error{spec.error().describe(), "--can"});
  auto fw = cs::parse_firmware(firmware_text);
  if (!fw) return report_bad_input(ctx, "odrive-emu", Error{fw.error().message, "--firmware"});
  auto ids = parse_axes(axes_text);
  if (!ids) return report_bad_input(ctx, "odrive-emu", ids.error());

  std::vector<std::uint8_t> drop;
  if (!drop_text.empty()) {
    auto d = parse_axes(drop_text);
    if (!d)
      return report_bad_input(ctx, "odrive-emu", Error{d.error().message, "--drop-heartbeat"});
    drop = *d;
  }
  std::optional<std::pair<std::uint8_t, std::uint32_t>> raise;
  if (!error_text.empty()) {
    const auto colon = error_text.find(':');
    if (colon == std::string::npos) {
      return report_bad_input(ctx, "odrive-emu",
                              Error{"must be ID:CODE, e.g. 0x0C:0x40", "--axis-error"});
    }
    auto node = parse_node(std::string_view(error_text).substr(0, colon), "--axis-error");
    auto code = parse_number(std::string_view(error_text).substr(colon + 1), "--axis-error");
    if (!node) return report_bad_input(ctx, "odrive-emu", node.error());
    if (!code || *code == 0) {
      return report_bad_input(ctx, "odrive-emu",
                              Error{"CODE must be non-zero error bits", "--axis-error"});
    }
    raise = std::make_pair(*node, *code);
  }
  for (std::uint8_t n : drop) {
    if (std::find(ids->begin(), ids->end(), n) == ids->end()) {
      return report_bad_input(ctx, "odrive-emu",
                              Error{hex2(n) + " is not one of --axes", "--drop-heartbeat"});
    }
  }
  if (raise && std::find(ids->begin(), ids->end(), raise->first) == ids->end()) {
    return report_bad_input(ctx, "odrive-emu",
                            Error{hex2(raise->first) + " is not one of --axes", "--axis-error"});
  }

  StopSignals signals;  // before the emulator thread exists
  hw::BusOpenOptions options;
  options.slcan_role = hw::SlcanRole::adapter;
  auto bus = hw::open_bus(*spec, options);
  if (!bus) {
    ctx.err << "wheg odrive-emu: " << bus.error().describe() << "\n";
    return kExitFailed;
  }
  std::string where = bus.value()->describe();
  if (auto* slcan = dynamic_cast<hw::SlcanBus*>(bus.value().get());
      slcan && !slcan->peer_path().empty()) {
    where = "a new pseudo-terminal: connect with --can slcan:" + slcan->peer_path();
  }

  hw::EmulatorConfig config;
  config.node_ids = *ids;
  config.firmware = *fw;
  config.calibrated = !uncalibrated;
  config.watchdog_timeout_s = *watchdog;
  config.log_capacity = 0;  // runs for hours: keep counters only
  hw::SteadyClock clock;
  hw::OdriveEmulator emulator(config, clock.now());
  if (world) emulator.set_plant(world.get());
  ctx.out << "odrive-emu: " << ids->size() << " axes " << hex2(ids->front()) << ".."
          << hex2(ids->back()) << " (" << (ids->size() + 1) / 2 << " boards), firmware "
          << cs::to_string(*fw) << ", heartbeat 100 ms, encoder 10 ms, on " << where
          << (world ? ", motors in the physics world of --sim " + *sim : std::string()) << "\n";
  ctx.out.flush();

  hw::EmulatorRunner runner(emulator, *bus.value(), clock);
  const hw::Nanoseconds start = clock.now();
  std::vector<std::uint8_t> last_state(ids->size(), cs::axis_state::idle);
  std::vector<std::uint32_t> last_error(ids->size(), 0);
  bool faults_applied = false;
  bool silenced = false;
  bool bus_reported = false;
  bool world_reported = false;
  double next_status_s = 1.0;
  std::uint64_t bad_input_reported = 0;
  double next_bad_input_report_s = 0.0;
  while (!signals.wait(50)) {
    const double t_s = hw::ns_to_seconds(clock.now() - start);
    if (*duration > 0.0 && t_s >= *duration) break;
    runner.with([&](hw::OdriveEmulator& emu) {
      if (!faults_applied && t_s >= *fault_after && (!drop.empty() || raise)) {
        for (std::uint8_t n : drop) emu.drop_heartbeats(n);
        if (raise) emu.raise_error(raise->first, raise->second, clock.now());
        ctx.out << "odrive-emu: t=" << seconds(t_s) << " s: faults injected\n";
        faults_applied = true;
      }
      if (!silenced && *silent_after >= 0.0 && t_s >= *silent_after) {
        emu.set_silent(true);
        ctx.out << "odrive-emu: t=" << seconds(t_s) << " s: silent (transmitting nothing)\n";
        silenced = true;
      }
      if (world && t_s >= next_status_s) {
        next_status_s += 1.0;
        const BodyPose pose = world->chassis_pose();
        char line[160];
        std::snprintf(line, sizeof line,
                      "odrive-emu: sim t=%.3f s x=%.4f m y=%.4f m z=%.4f m motors %s\n",
                      world->time_s(), pose.p_world_body_m[0], pose.p_world_body_m[1],
                      pose.p_world_body_m[2], world->motors_on() ? "on" : "idle");
        ctx.err << line;
        ctx.err.flush();
      }
      if (world && world->error() && !world_reported) {
        ctx.err << "wheg odrive-emu: the physics world broke: " << world->error()->describe()
                << " (the robot stays where it was)\n";
        world_reported = true;
      }
      for (std::size_t i = 0; i < emu.axes().size(); ++i) {
        const auto& a = emu.axes()[i];
        if (a.state != last_state[i] || a.error != last_error[i]) {
          char line[160];
          std::snprintf(line, sizeof line, "odrive-emu: t=%.3f s: axis 0x%02X %s, error 0x%08X\n",
                        t_s, a.node_id, cs::axis_state_name(a.state).c_str(), a.error);
          ctx.out << line;
          last_state[i] = a.state;
          last_error[i] = a.error;
        }
      }
    });
    // Garbled input is a rate, reported at most once a second while it goes on.
    if (const auto st = bus.value()->stats();
        st.bad_input != bad_input_reported && t_s >= next_bad_input_report_s) {
      ctx.err << "odrive-emu: t=" << seconds(t_s) << " s: " << st.bad_input
              << " bad input lines so far (" << st.bad_lines_last_100
              << " of the last 100 lines), each answered with BEL and dropped\n";
      bad_input_reported = st.bad_input;
      next_bad_input_report_s = t_s + 1.0;
    }
    if (!bus_reported) {
      if (auto e = bus.value()->error()) {
        ctx.err << "wheg odrive-emu: " << e->describe() << " (the motors keep their state)\n";
        bus_reported = true;
      }
    }
    ctx.out.flush();
  }
  runner.stop();
  ctx.out << "odrive-emu: stopped after " << seconds(hw::ns_to_seconds(clock.now() - start))
          << " s: " << emulator.frames_sent() << " frames sent, " << emulator.commands_received()
          << " commands received\n";
  return kExitOk;
}

}  // namespace wheg::app
