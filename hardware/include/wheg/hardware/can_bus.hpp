#pragma once
// A CAN bus as the hardware backend and the emulator see it: send a frame, receive the next
// one with a timeout, close. Three implementations: SocketCAN (socketcan_bus.hpp), SLCAN over
// a serial device (slcan.hpp) and an in-memory bus for tests (memory_bus.hpp).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <wheg/core/expected.hpp>
#include <wheg/hardware/can_frame.hpp>
#include <wheg/hardware/clock.hpp>

namespace wheg::hardware {

// What crossed the bus and what went wrong, for `get status`, logs and tests.
struct BusStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t send_failures = 0;       // frames refused (transmit buffer full, adapter error)
  std::uint64_t rx_overruns = 0;         // frames lost because the receiver did not keep up
  std::uint64_t bad_input = 0;           // malformed SLCAN lines, adapter error replies
  std::uint32_t bad_lines_last_100 = 0;  // SLCAN: the rate, bad among the last 100 lines
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Queues one frame for transmission. May be called from any thread (the emergency stop
  // sends from the caller's thread). Fails on a closed bus, a dead link, and when the frame
  // cannot be queued; a failure to queue one frame does not by itself fail the bus. A bus
  // that failed on its receive side only (a garbled stream) still sends, so that a stop
  // gets out.
  virtual Status send(const CanFrame& frame) = 0;

  // Several frames in order, as one write where the transport allows it (SLCAN: one
  // syscall for a tick's eight targets). Stops at the first failure.
  virtual Status send_many(std::span<const CanFrame> frames) {
    for (const CanFrame& f : frames) {
      if (auto s = send(f); !s) return s;
    }
    return {};
  }

  // The next received frame, waiting up to `timeout` (zero: only what has arrived). An
  // empty optional means nothing arrived in time; an error means the bus has failed (the
  // error stays: every later call returns it). One receiving thread at a time.
  virtual Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) = 0;

  // Releases the device. Idempotent; later calls fail with "closed".
  virtual void close() noexcept = 0;

  // The error that failed the bus (link lost, device gone, too much garbage), if any.
  virtual std::optional<Error> error() const = 0;

  // "slcan:/dev/ttyACM0", "socketcan:can0", "mem:test".
  virtual std::string describe() const = 0;

  virtual BusStats stats() const = 0;
};

// A parsed --can value.
struct BusSpec {
  enum class Kind { slcan, socketcan, memory };
  Kind kind = Kind::slcan;
  std::string target;       // device path, interface name, or memory bus name
  bool create_pty = false;  // slcan:pty: make a new pseudo-terminal, the peer opens it
  std::uint32_t bitrate_bps = 1'000'000;  // CAN bit rate (SLCAN S-code; SocketCAN: set by ip)
  std::uint32_t serial_baud = 921'600;    // tty line speed (ignored by USB CDC adapters)
};

// slcan:PATH[,bitrate=N][,baud=N] | slcan:pty | socketcan:IFACE | mem:NAME.
// Errors name what is wrong and show the accepted forms.
Expected<BusSpec> parse_bus_spec(std::string_view text);
std::string to_string(const BusSpec& spec);

class MemoryBusRegistry;

// Which end of an SLCAN link this process plays: the host (sends S8/O, waits for the
// adapter's acknowledgements) or the adapter (answers them: the emulator's side).
enum class SlcanRole { host, adapter };

struct BusOpenOptions {
  SlcanRole slcan_role = SlcanRole::host;
  Nanoseconds open_timeout = Nanoseconds(500'000'000);  // SLCAN handshake
  MemoryBusRegistry* memory = nullptr;                  // where mem:NAME buses live
  std::uint32_t max_bad_lines = 8;  // SLCAN: malformed lines tolerated per 100 lines
};

// Opens the bus a spec names. The error says what failed and how to fix it (e.g. a kernel
// without CAN support, a device that is not a terminal, an adapter that never answered).
Expected<std::unique_ptr<CanBus>> open_bus(const BusSpec& spec, const BusOpenOptions& options);

}  // namespace wheg::hardware
