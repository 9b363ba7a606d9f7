#pragma once
// SLCAN (Lawicel ASCII) over a serial device: USB-CAN adapters (CANable, USBtin), Linux
// slcand, or a pseudo-terminal with the ODrive emulator on the other end (facts.md 5).
// The text codec is pure and tested alone; SlcanBus adds the tty, the handshake and the
// error budget that turns a garbled stream or a lost link into a bus error.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <wheg/hardware/can_bus.hpp>

namespace wheg::hardware {
namespace slcan {

inline constexpr char kOk = '\r';
inline constexpr char kError = '\a';         // BEL
inline constexpr std::size_t kMaxLine = 40;  // longest valid line: T + 8 + 1 + 16 + 4 = 30

// The S-code digit for a bit rate (S0 10k .. S8 1M), if the rate has one.
std::optional<char> bitrate_code(std::uint32_t bitrate_bps);

// The Lawicel text of a frame, CR included: "t00C8...\r", "T...", "r00C0\r", "R...".
std::string encode(const CanFrame& frame);
// Appends into a caller buffer of at least kMaxLine bytes; returns the length written.
std::size_t encode(const CanFrame& frame, char* out);

// A frame line without its CR ("t00C2ABCD", with an optional 4-digit timestamp after the
// data). The error says what is wrong with the line.
Expected<CanFrame> parse_frame(std::string_view line);

// What one terminated piece of the byte stream was.
struct Event {
  enum class Kind {
    frame,      // t/T/r/R line
    ok,         // a bare CR: acknowledgement
    tx_ack,     // "z" / "Z": the adapter transmitted our frame
    error,      // BEL: the other end refused a command
    text,       // any other well-formed line: a command (adapter side) or a reply (V, N, F)
    malformed,  // a bad frame line, a control byte in a line, or a line too long
  };
  Kind kind = Kind::malformed;
  CanFrame frame{};
  std::string_view line;  // the line without its terminator; valid during the callback
  std::string_view why;   // for malformed lines
};

// Splits a byte stream into events. Keeps a partial line between feeds; never allocates.
class Parser {
 public:
  template <typename OnEvent>
  void feed(std::string_view bytes, OnEvent&& on_event);

 private:
  template <typename OnEvent>
  void finish_line(OnEvent& on_event);

  char line_[kMaxLine] = {};
  std::size_t length_ = 0;
  bool overflow_ = false;  // past kMaxLine: swallow until the next terminator
  bool bad_byte_ = false;
};

}  // namespace slcan

// A pseudo-terminal pair in raw mode: for tests, benchmarks and `slcan:pty`.
struct PtyPair {
  int master_fd = -1;
  int slave_fd = -1;
  std::string slave_path;  // /dev/pts/N
};
Expected<PtyPair> open_pty_pair();

struct SlcanOptions {
  SlcanRole role = SlcanRole::host;
  std::uint32_t bitrate_bps = 1'000'000;
  Nanoseconds open_timeout = Nanoseconds(500'000'000);
  // Error budget (host role): more than this many malformed lines or BEL replies among the
  // last 100 lines fails the bus (a wrong line speed, a wrong device, electrical noise on a
  // UART), which the backend turns into a fault. The adapter role (the emulator) never fails
  // on garbage: it answers each bad line with BEL, drops it, resynchronises at the next CR,
  // and reports the rate in stats().bad_lines_last_100, as a Lawicel adapter does.
  std::uint32_t max_bad_lines = 8;
  std::size_t tx_buffer_bytes = 8192;  // bytes queued when the tty is not being read
};

class SlcanBus final : public CanBus {
 public:
  // Opens a serial device in raw mode at `serial_baud`, locks it (flock) against a second
  // program, and (host role) runs the handshake C, S<n>, O.
  static Expected<std::unique_ptr<SlcanBus>> open(const std::string& path,
                                                  std::uint32_t serial_baud, SlcanOptions options);
  // Takes ownership of an open file descriptor (a pty end); runs the handshake as open().
  // `keepalive_fd`, when given, is closed with the bus (the slave end a created pty holds
  // so that the master never sees a hang-up while no peer is connected).
  static Expected<std::unique_ptr<SlcanBus>> adopt(int fd, std::string name, SlcanOptions options,
                                                   int keepalive_fd = -1);
  // A new pseudo-terminal; this bus is its master end, the peer opens peer_path().
  static Expected<std::unique_ptr<SlcanBus>> create_pty(SlcanOptions options);

  ~SlcanBus() override;
  SlcanBus(const SlcanBus&) = delete;
  SlcanBus& operator=(const SlcanBus&) = delete;

  Status send(const CanFrame& frame) override;
  Status send_many(std::span<const CanFrame> frames) override;
  Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) override;
  void close() noexcept override;
  std::optional<Error> error() const override;
  std::string describe() const override { return "slcan:" + name_; }
  BusStats stats() const override;

  // The path a peer opens for a bus made by create_pty(); empty otherwise.
  const std::string& peer_path() const { return peer_path_; }
  // Adapter role: whether the host has opened the channel (O or L).
  bool channel_open() const { return channel_open_.load(); }
  // Writes bytes as they are, bypassing the codec: fault injection for tests.
  Status write_raw(std::string_view bytes);

 private:
  SlcanBus(int fd, std::string name, SlcanOptions options, int keepalive_fd);

  Status handshake();
  Status write_bytes(std::string_view bytes);  // tx mutex held by the caller
  Status flush_pending_locked();
  Status fail(Error error);
  // Reads what the tty has (waiting up to timeout) into the parser. False on failure.
  bool pump(Nanoseconds timeout);
  void on_event(const slcan::Event& event);
  // Answers a command line; false when the answer was BEL.
  bool on_adapter_command(std::string_view line);
  void count_line(bool bad);

  int fd_ = -1;
  int keepalive_fd_ = -1;
  std::string name_;
  std::string peer_path_;
  SlcanOptions options_;

  mutable std::mutex mutex_;  // tx path, failure, stats
  std::string tx_pending_;
  std::optional<Error> failure_;
  bool link_dead_ = false;  // the tty itself failed (hang-up, EIO): nothing gets out either
  BusStats stats_{};
  bool closed_ = false;

  // Receive side: one thread at a time, no lock.
  slcan::Parser parser_;
  static constexpr std::size_t kRxCapacity = 1024;
  CanFrame rx_[kRxCapacity];
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  std::uint64_t window_bits_[2] = {0, 0};  // last 100 lines: 1 = bad
  std::uint32_t window_pos_ = 0;
  std::uint32_t window_bad_ = 0;
  std::uint32_t acks_ok_ = 0;  // handshake bookkeeping
  std::uint32_t acks_error_ = 0;
  std::string last_bad_;  // the last malformed line, for the error message
  bool drained_ = false;  // the last read emptied the tty

  std::atomic<bool> channel_open_{false};
};

// ---- Parser template definitions -------------------------------------------------------

namespace slcan {

template <typename OnEvent>
void Parser::feed(std::string_view bytes, OnEvent&& on_event) {
  for (char c : bytes) {
    if (c == kOk) {
      finish_line(on_event);
    } else if (c == kError) {
      if (length_ > 0 || overflow_ || bad_byte_) finish_line(on_event);
      Event e;
      e.kind = Event::Kind::error;
      on_event(e);
    } else if (c == '\n' && length_ == 0 && !overflow_ && !bad_byte_) {
      // LF after CR from tools that send CRLF: harmless.
    } else if (overflow_) {
      // swallowing the rest of an over-long line
    } else if (length_ == kMaxLine) {
      overflow_ = true;
    } else {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u > 0x7E) bad_byte_ = true;
      line_[length_++] = c;
    }
  }
}

template <typename OnEvent>
void Parser::finish_line(OnEvent& on_event) {
  Event e;
  e.line = std::string_view(line_, length_);
  if (overflow_) {
    e.kind = Event::Kind::malformed;
    e.why = "line too long";
  } else if (bad_byte_) {
    e.kind = Event::Kind::malformed;
    e.why = "control or non-ASCII byte in line";
  } else if (length_ == 0) {
    e.kind = Event::Kind::ok;
  } else {
    const char k = line_[0];
    if (k == 't' || k == 'T' || k == 'r' || k == 'R') {
      auto f = parse_frame(e.line);
      if (f) {
        e.kind = Event::Kind::frame;
        e.frame = *f;
      } else {
        e.kind = Event::Kind::malformed;
        e.why = "bad frame";
      }
    } else if ((k == 'z' || k == 'Z') && length_ == 1) {
      e.kind = Event::Kind::tx_ack;
    } else if ((k >= 'A' && k <= 'Z') || (k >= 'a' && k <= 'z')) {
      e.kind = Event::Kind::text;
    } else {
      e.kind = Event::Kind::malformed;
      e.why = "unknown line";
    }
  }
  on_event(e);
  length_ = 0;
  overflow_ = false;
  bad_byte_ = false;
}

}  // namespace slcan
}  // namespace wheg::hardware
