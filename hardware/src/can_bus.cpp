#include <charconv>
#include <string>
#include <utility>

#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/slcan.hpp>
#include <wheg/hardware/socketcan_bus.hpp>

namespace wheg::hardware {
namespace {

constexpr const char* kForms =
    " (expected slcan:PATH[,bitrate=N][,baud=N], slcan:pty, socketcan:IFACE or mem:NAME)";

Error spec_error(std::string_view text, const std::string& why) {
  // Appended rather than `"\"" + std::string(text) + "\""`: at -O3 GCC 12 warns a false
  // -Wrestrict on that chain (GCC PR 105329).
  std::string quoted;
  quoted.reserve(text.size() + 2);
  quoted += '"';
  quoted += text;
  quoted += '"';
  return Error{why + kForms, std::move(quoted)};
}

// 0 for anything that is not a plain decimal number (0 is never a valid option value).
std::uint32_t parse_u32(std::string_view s) {
  std::uint32_t v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) return 0;
  return v;
}

}  // namespace

Expected<BusSpec> parse_bus_spec(std::string_view text) {
  const auto colon = text.find(':');
  if (text.empty()) return spec_error(text, "empty bus");
  if (colon == std::string_view::npos) return spec_error(text, "no bus kind");
  const std::string_view kind = text.substr(0, colon);
  std::string_view rest = text.substr(colon + 1);
  BusSpec spec;
  if (kind == "slcan") {
    spec.kind = BusSpec::Kind::slcan;
    // Options after the path: slcan:/dev/ttyACM0,bitrate=500000,baud=115200
    const auto comma = rest.find(',');
    std::string_view options = comma == std::string_view::npos ? "" : rest.substr(comma + 1);
    rest = rest.substr(0, comma);
    if (rest.empty()) return spec_error(text, "slcan needs a device path");
    spec.target = std::string(rest);
    spec.create_pty = rest == "pty";
    while (!options.empty()) {
      const auto next = options.find(',');
      const std::string_view opt = options.substr(0, next);
      options = next == std::string_view::npos ? "" : options.substr(next + 1);
      const auto eq = opt.find('=');
      const std::string_view key = opt.substr(0, eq);
      const std::uint32_t value = eq == std::string_view::npos ? 0 : parse_u32(opt.substr(eq + 1));
      if (key == "bitrate") {
        if (value == 0 || !slcan::bitrate_code(value)) {
          return spec_error(text,
                            "bitrate must be one of 10000, 20000, 50000, 100000, 125000, 250000, "
                            "500000, 800000, 1000000");
        }
        spec.bitrate_bps = value;
      } else if (key == "baud") {
        if (value < 9600 || value > 3'000'000) {
          return spec_error(text, "baud must be a serial line speed from 9600 to 3000000");
        }
        spec.serial_baud = value;
      } else {
        return spec_error(
            text, "unknown slcan option \"" + std::string(opt) + "\" (known: bitrate=N, baud=N)");
      }
    }
  } else if (kind == "socketcan") {
    spec.kind = BusSpec::Kind::socketcan;
    if (rest.empty()) return spec_error(text, "socketcan needs an interface name (can0)");
    if (rest.size() > 15) return spec_error(text, "interface names have at most 15 characters");
    spec.target = std::string(rest);
  } else if (kind == "mem") {
    spec.kind = BusSpec::Kind::memory;
    if (rest.empty()) return spec_error(text, "mem needs a name");
    spec.target = std::string(rest);
  } else {
    return spec_error(text, "unknown bus kind \"" + std::string(kind) + "\"");
  }
  return spec;
}

std::string to_string(const BusSpec& spec) {
  switch (spec.kind) {
    case BusSpec::Kind::slcan:
      return "slcan:" + spec.target;
    case BusSpec::Kind::socketcan:
      return "socketcan:" + spec.target;
    case BusSpec::Kind::memory:
      return "mem:" + spec.target;
  }
  return "?";
}

Expected<std::unique_ptr<CanBus>> open_bus(const BusSpec& spec, const BusOpenOptions& options) {
  switch (spec.kind) {
    case BusSpec::Kind::socketcan:
      return open_socketcan(spec.target);
    case BusSpec::Kind::memory: {
      if (options.memory == nullptr) {
        return Error{
            "in-memory buses exist only inside one program (tests); use slcan: or "
            "socketcan:",
            to_string(spec)};
      }
      return options.memory->get(spec.target).connect();
    }
    case BusSpec::Kind::slcan: {
      SlcanOptions o;
      o.role = options.slcan_role;
      o.bitrate_bps = spec.bitrate_bps;
      o.open_timeout = options.open_timeout;
      o.max_bad_lines = options.max_bad_lines;
      if (spec.create_pty) {
        if (options.slcan_role == SlcanRole::host) {
          return Error{
              "slcan:pty makes a new pseudo-terminal for a peer to open: give it to the "
              "emulator (wheg odrive-emu --can slcan:pty) and the path it prints here",
              to_string(spec)};
        }
        auto bus = SlcanBus::create_pty(o);
        if (!bus) return bus.error();
        return std::unique_ptr<CanBus>(std::move(bus).value());
      }
      auto bus = SlcanBus::open(spec.target, spec.serial_baud, o);
      if (!bus) return bus.error();
      return std::unique_ptr<CanBus>(std::move(bus).value());
    }
  }
  return Error{"unknown bus kind", to_string(spec)};
}

}  // namespace wheg::hardware
