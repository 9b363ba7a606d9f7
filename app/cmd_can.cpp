// `wheg can dump`: frames from a CAN bus, decoded as ODrive CANSimple, one per line (candump
// with the protocol applied).

#include <cstdio>
#include <ostream>

#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/odrive_axis.hpp>

#include "command.hpp"
#include "stop_signals.hpp"

namespace wheg::app {
namespace {

namespace hw = wheg::hardware;
namespace cs = wheg::hardware::cansimple;

std::string frame_line(double t_s, const hw::CanFrame& f, const hw::AxisSet* axes,
                       cs::Firmware fw) {
  std::string id = hw::to_string(f);
  id = id.substr(0, id.find('#'));
  std::string bytes;
  if (f.rtr) {
    bytes = "remote";
  } else {
    for (std::size_t i = 0; i < f.dlc; ++i) {
      char b[4];
      std::snprintf(b, sizeof b, "%02X ", f.data[i]);
      bytes += b;
    }
  }
  char head[96];
  std::snprintf(head, sizeof head, "%12.6f  %8s  [%u]  %-24s ", t_s, id.c_str(),
                static_cast<unsigned>(f.dlc), bytes.c_str());
  std::string line = head;
  auto m = cs::decode(f, fw);
  if (!m) return line + "?? " + m.error().message;
  const auto hub = axes != nullptr ? axes->hub_of(m->node_id) : std::nullopt;
  char node[16];
  std::snprintf(node, sizeof node, "node 0x%02X", m->node_id);
  char who[40];
  std::snprintf(who, sizeof who, "%-26s", hub ? axes->axes()[*hub].label.c_str() : node);
  return line + who + "  " + cs::describe(*m, fw);
}

int dump(CommandContext& ctx) {
  const auto can = ctx.args.text("can");
  auto count = ctx.args.integer_or("count", 0, 0, 1'000'000'000);
  auto timeout = ctx.args.number_or("timeout", 0.0, Range::non_negative());
  const std::string firmware_text = ctx.args.text_or("firmware", "0.5");
  const std::string robot_spec = ctx.args.text_or("robot", "");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, "can dump", s.error());
  if (!can) return report_bad_input(ctx, "can dump", Error{"is required", "--can"});
  if (!count) return report_bad_input(ctx, "can dump", count.error());
  if (!timeout) return report_bad_input(ctx, "can dump", timeout.error());
  auto fw = cs::parse_firmware(firmware_text);
  if (!fw) return report_bad_input(ctx, "can dump", Error{fw.error().message, "--firmware"});
  auto spec = hw::parse_bus_spec(*can);
  if (!spec) return report_bad_input(ctx, "can dump", Error{spec.error().describe(), "--can"});
  auto robot = load_robot(ctx.paths, robot_spec);
  if (!robot) return report_bad_input(ctx, "can dump", robot.error());
  auto axes = hw::AxisSet::from_robot(*robot);

  StopSignals signals;
  hw::BusOpenOptions options;
  options.slcan_role = hw::SlcanRole::host;
  auto bus = hw::open_bus(*spec, options);
  if (!bus) {
    ctx.err << "wheg can dump: " << bus.error().describe() << "\n";
    return kExitFailed;
  }
  ctx.err << "wheg can dump: listening on " << bus.value()->describe() << " (firmware "
          << cs::to_string(*fw) << ")\n";

  hw::SteadyClock clock;
  const hw::Nanoseconds start = clock.now();
  hw::Nanoseconds last_frame = start;
  const hw::Nanoseconds idle_limit = hw::seconds_to_ns(*timeout);
  long long printed = 0;
  while (*count == 0 || printed < *count) {
    if (signals.raised()) break;
    auto r = bus.value()->receive(hw::Nanoseconds(50'000'000));
    if (!r) {
      ctx.err << "wheg can dump: " << r.error().describe() << "\n";
      return kExitFailed;
    }
    const hw::Nanoseconds now = clock.now();
    if (!r->has_value()) {
      if (idle_limit > hw::Nanoseconds(0) && now - last_frame >= idle_limit) break;
      continue;
    }
    last_frame = now;
    ctx.out << frame_line(hw::ns_to_seconds(now - start), **r, axes ? &*axes : nullptr, *fw)
            << "\n";
    ctx.out.flush();
    ++printed;
  }
  if (*count > 0 && printed < *count) {
    ctx.err << "wheg can dump: " << printed << " of " << *count << " frames before stopping\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

const char* cmd_can_summary() {
  return "CAN bus tools: dump frames decoded as ODrive CANSimple";
}

int cmd_can(CommandContext& ctx) {
  const auto& words = ctx.args.positional();
  if (ctx.args.wants_help() || words.empty()) {
    (words.empty() && !ctx.args.wants_help() ? ctx.err : ctx.out)
        << "usage: wheg can dump --can slcan:PATH|socketcan:IFACE [--count N] [--timeout S]\n"
           "                     [--firmware 0.5|0.6] [--robot FILE|NAME]\n"
           "Prints every frame on the bus, one per line: time [s], id, length, bytes, the axis\n"
           "it belongs to (from the robot description's node ids) and the CANSimple message.\n"
           "  --can       slcan:/dev/ttyACM0[,bitrate=1000000][,baud=921600] (a USB adapter or a\n"
           "              pseudo-terminal), or socketcan:can0 (bring it up with ip link first)\n"
           "  --count N   stop after N frames (exit 1 if fewer arrive before --timeout or ^C)\n"
           "  --timeout S stop after S seconds without a frame (default: run until ^C)\n"
           "  --firmware  the ODrive firmware's layout for Heartbeat and Get_Error (0.5)\n";
    return words.empty() && !ctx.args.wants_help() ? kExitBadInput : kExitOk;
  }
  if (words[0] == "dump" && words.size() == 1) return dump(ctx);
  return report_bad_input(ctx, "can",
                          Error{"unknown subcommand \"" + words[0] + "\" (known: dump)", ""});
}

}  // namespace wheg::app
