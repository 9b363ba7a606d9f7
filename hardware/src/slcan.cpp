#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <wheg/hardware/slcan.hpp>

namespace wheg::hardware {
namespace slcan {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr std::uint32_t kBitrates[] = {10'000,  20'000,  50'000,  100'000,  125'000,
                                       250'000, 500'000, 800'000, 1'000'000};

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool parse_hex(std::string_view s, std::uint32_t& out) {
  std::uint32_t v = 0;
  for (char c : s) {
    const int h = hex_value(c);
    if (h < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  out = v;
  return true;
}

}  // namespace

std::optional<char> bitrate_code(std::uint32_t bitrate_bps) {
  for (std::size_t i = 0; i < std::size(kBitrates); ++i) {
    if (kBitrates[i] == bitrate_bps) return static_cast<char>('0' + i);
  }
  return std::nullopt;
}

std::size_t encode(const CanFrame& frame, char* out) {
  std::size_t n = 0;
  out[n++] = frame.extended ? (frame.rtr ? 'R' : 'T') : (frame.rtr ? 'r' : 't');
  const int id_digits = frame.extended ? 8 : 3;
  for (int i = id_digits - 1; i >= 0; --i) out[n++] = kHex[(frame.id >> (4 * i)) & 0xF];
  const std::uint8_t dlc = frame.dlc > kCanMaxDlc ? kCanMaxDlc : frame.dlc;
  out[n++] = static_cast<char>('0' + dlc);
  if (!frame.rtr) {
    for (std::size_t i = 0; i < dlc; ++i) {
      out[n++] = kHex[frame.data[i] >> 4];
      out[n++] = kHex[frame.data[i] & 0xF];
    }
  }
  out[n++] = kOk;
  return n;
}

std::string encode(const CanFrame& frame) {
  char buf[kMaxLine];
  const std::size_t n = encode(frame, buf);
  return std::string(buf, n);
}

Expected<CanFrame> parse_frame(std::string_view line) {
  if (line.empty()) return Error{"empty line", ""};
  const char kind = line[0];
  if (kind != 't' && kind != 'T' && kind != 'r' && kind != 'R') {
    return Error{"a frame line starts with t, T, r or R", ""};
  }
  CanFrame f;
  f.extended = kind == 'T' || kind == 'R';
  f.rtr = kind == 'r' || kind == 'R';
  const std::size_t id_digits = f.extended ? 8 : 3;
  if (line.size() < 1 + id_digits + 1) return Error{"line too short for id and length", ""};
  if (!parse_hex(line.substr(1, id_digits), f.id)) return Error{"id is not hexadecimal", ""};
  if (!f.extended && f.id > kStandardIdMax) return Error{"standard id above 0x7FF", ""};
  if (f.extended && f.id > kExtendedIdMax) return Error{"extended id above 0x1FFFFFFF", ""};
  const char d = line[1 + id_digits];
  if (d < '0' || d > '8') return Error{"length digit must be 0-8", ""};
  f.dlc = static_cast<std::uint8_t>(d - '0');
  std::size_t pos = 2 + id_digits;
  if (!f.rtr) {
    if (line.size() < pos + 2u * f.dlc) return Error{"fewer data bytes than the length says", ""};
    for (std::size_t i = 0; i < f.dlc; ++i) {
      std::uint32_t b = 0;
      if (!parse_hex(line.substr(pos, 2), b)) return Error{"data is not hexadecimal", ""};
      f.data[i] = static_cast<std::uint8_t>(b);
      pos += 2;
    }
  }
  const std::size_t rest = line.size() - pos;
  if (rest == 4) {  // timestamp (Z1): milliseconds, ignored
    std::uint32_t ts = 0;
    if (!parse_hex(line.substr(pos, 4), ts)) return Error{"timestamp is not hexadecimal", ""};
  } else if (rest != 0) {
    return Error{"unexpected characters after the data", ""};
  }
  return f;
}

}  // namespace slcan

// ---- pseudo-terminals ------------------------------------------------------------------

namespace {

std::string errno_text(int err) {
  return std::string(std::strerror(err));
}

bool make_raw(int fd, speed_t speed, std::string& why) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    why = "tcgetattr: " + errno_text(errno);
    return false;
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  // VMIN 1 with O_NONBLOCK: an empty tty reads EAGAIN, so a read of 0 means hang-up. (With
  // VMIN 0 an empty tty reads 0 and a lost link would look like silence.)
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  if (speed != B0) {
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
  }
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    why = "tcsetattr: " + errno_text(errno);
    return false;
  }
  return true;
}

std::optional<speed_t> speed_constant(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    default:
      return std::nullopt;
  }
}

bool set_nonblocking(int fd) {
  const int flags = fcntl(fd, F_GETFL);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 24)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F && c != '"' && c != '\\') {
      out.push_back(c);
    } else {
      constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out.push_back(hex[u >> 4]);
      out.push_back(hex[u & 0xF]);
    }
  }
  if (s.size() > 24) out += "...";
  return out;
}

Nanoseconds monotonic_now() {
  return SteadyClock().now();
}

}  // namespace

Expected<PtyPair> open_pty_pair() {
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) return Error{"posix_openpt: " + errno_text(errno), "pty"};
  char name[128] = {};
  if (grantpt(master) != 0 || unlockpt(master) != 0 || ptsname_r(master, name, sizeof name) != 0) {
    const int err = errno;
    ::close(master);
    return Error{"cannot prepare the pseudo-terminal: " + errno_text(err), "pty"};
  }
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave < 0) {
    const int err = errno;
    ::close(master);
    return Error{std::string("cannot open ") + name + ": " + errno_text(err), "pty"};
  }
  std::string why;
  if (!make_raw(slave, B0, why)) {
    ::close(master);
    ::close(slave);
    return Error{why, "pty"};
  }
  return PtyPair{master, slave, name};
}

// ---- SlcanBus --------------------------------------------------------------------------

SlcanBus::SlcanBus(int fd, std::string name, SlcanOptions options, int keepalive_fd)
    : fd_(fd), keepalive_fd_(keepalive_fd), name_(std::move(name)), options_(options) {
  tx_pending_.reserve(options_.tx_buffer_bytes);
}

SlcanBus::~SlcanBus() {
  close();
}

Expected<std::unique_ptr<SlcanBus>> SlcanBus::open(const std::string& path,
                                                   std::uint32_t serial_baud,
                                                   SlcanOptions options) {
  const std::string field = "slcan:" + path;
  const auto speed = speed_constant(serial_baud);
  if (!speed) return Error{"unsupported serial line speed " + std::to_string(serial_baud), field};
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) {
      return Error{"no such device (is the adapter plugged in? try ls /dev/ttyACM* /dev/ttyUSB*)",
                   field};
    }
    if (err == EACCES) {
      return Error{"permission denied (add the user to the dialout group)", field};
    }
    return Error{"cannot open: " + errno_text(err), field};
  }
  if (!isatty(fd)) {
    ::close(fd);
    return Error{"not a terminal: SLCAN needs a serial device or a pseudo-terminal", field};
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return Error{"in use by another program (the device is locked)", field};
  }
  std::string why;
  if (!make_raw(fd, *speed, why)) {
    ::close(fd);
    return Error{why, field};
  }
  tcflush(fd, TCIOFLUSH);  // stale frames from before we opened
  return adopt(fd, path, options);
}

Expected<std::unique_ptr<SlcanBus>> SlcanBus::adopt(int fd, std::string name, SlcanOptions options,
                                                    int keepalive_fd) {
  if (!set_nonblocking(fd)) {
    const int err = errno;
    ::close(fd);
    if (keepalive_fd >= 0) ::close(keepalive_fd);
    return Error{"fcntl(O_NONBLOCK): " + errno_text(err), "slcan:" + name};
  }
  std::unique_ptr<SlcanBus> bus(new SlcanBus(fd, std::move(name), options, keepalive_fd));
  if (options.role == SlcanRole::host) {
    if (auto s = bus->handshake(); !s) return s.error();
  }
  return bus;
}

Expected<std::unique_ptr<SlcanBus>> SlcanBus::create_pty(SlcanOptions options) {
  auto pty = open_pty_pair();
  if (!pty) return pty.error();
  auto bus = adopt(pty->master_fd, pty->slave_path, options, pty->slave_fd);
  if (!bus) return bus.error();
  bus.value()->peer_path_ = pty->slave_path;
  return bus;
}

Status SlcanBus::handshake() {
  const auto code = slcan::bitrate_code(options_.bitrate_bps);
  if (!code) {
    return Error{"no SLCAN code for bit rate " + std::to_string(options_.bitrate_bps), describe()};
  }
  // One command at a time, each waiting for its answer: some adapters stay silent on C when
  // the channel is already closed, so its answer is optional.
  struct Step {
    std::string text;
    bool must_answer;
    const char* refused;
  };
  const Step steps[] = {
      {"C\r", false, nullptr},
      {std::string("S") + *code + "\r", true, "refused the bit rate"},
      {"O\r", true, "refused to open the channel"},
  };
  for (const Step& step : steps) {
    {
      std::lock_guard lock(mutex_);
      if (auto s = write_bytes(step.text); !s) return s;
    }
    acks_ok_ = 0;
    acks_error_ = 0;
    const Nanoseconds wait = step.must_answer
                                 ? options_.open_timeout
                                 : std::min(options_.open_timeout, Nanoseconds(100'000'000));
    const Nanoseconds deadline = monotonic_now() + wait;
    while (acks_ok_ + acks_error_ == 0) {
      const Nanoseconds left = deadline - monotonic_now();
      if (left <= Nanoseconds(0)) break;
      if (!pump(left)) return error().value_or(Error{"bus closed", describe()});
    }
    if (acks_ok_ + acks_error_ == 0 && step.must_answer) {
      const std::string cmd = step.text.substr(0, step.text.size() - 1);
      char secs[32];
      std::snprintf(secs, sizeof secs, "%.2f", ns_to_seconds(options_.open_timeout));
      return fail(Error{"no answer to " + cmd + " within " + secs +
                            " s: is this an SLCAN adapter, and is nothing else using it?",
                        describe()});
    }
    if (acks_error_ > 0 && step.must_answer) {
      return fail(Error{std::string("the adapter ") + step.refused + " (" +
                            step.text.substr(0, step.text.size() - 1) + ")",
                        describe()});
    }
  }
  // Frames from before the channel was ours, and the expected refusal of C, do not count.
  rx_head_ = 0;
  rx_size_ = 0;
  window_bits_[0] = window_bits_[1] = 0;
  window_bad_ = 0;
  std::lock_guard lock(mutex_);
  stats_ = BusStats{};
  return {};
}

Status SlcanBus::fail(Error error) {
  std::lock_guard lock(mutex_);
  if (!failure_) failure_ = std::move(error);
  return *failure_;
}

Status SlcanBus::flush_pending_locked() {
  while (!tx_pending_.empty()) {
    const ssize_t n = ::write(fd_, tx_pending_.data(), tx_pending_.size());
    if (n > 0) {
      tx_pending_.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return {};
    const int err = n < 0 ? errno : EIO;
    link_dead_ = true;
    if (!failure_) failure_ = Error{"link lost (write: " + errno_text(err) + ")", describe()};
    return *failure_;
  }
  return {};
}

Status SlcanBus::write_bytes(std::string_view bytes) {
  // A failed receive side (garbage) still lets frames out: the stop must get through.
  if (link_dead_ && failure_) return *failure_;
  if (closed_) return Error{"bus closed", describe()};
  if (auto s = flush_pending_locked(); !s) return s;
  if (!tx_pending_.empty()) {
    if (tx_pending_.size() + bytes.size() > options_.tx_buffer_bytes) {
      ++stats_.send_failures;
      return Error{"transmit buffer full: the other end is not reading", describe()};
    }
    tx_pending_.append(bytes);
    return {};
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    const int err = n < 0 ? errno : EIO;
    link_dead_ = true;
    if (!failure_) failure_ = Error{"link lost (write: " + errno_text(err) + ")", describe()};
    return *failure_;
  }
  if (done < bytes.size()) tx_pending_.append(bytes.substr(done));
  return {};
}

Status SlcanBus::send(const CanFrame& frame) {
  if (!frame.valid()) return Error{"invalid frame " + to_string(frame), describe()};
  char buf[slcan::kMaxLine];
  const std::size_t n = slcan::encode(frame, buf);
  std::lock_guard lock(mutex_);
  if (options_.role == SlcanRole::adapter && !channel_open_.load()) {
    ++stats_.send_failures;
    return Error{"channel not open (the host has not sent O)", describe()};
  }
  auto s = write_bytes(std::string_view(buf, n));
  if (s) ++stats_.frames_sent;
  return s;
}

Status SlcanBus::send_many(std::span<const CanFrame> frames) {
  constexpr std::size_t kBatch = 16;
  char buf[kBatch * slcan::kMaxLine];
  while (!frames.empty()) {
    const std::size_t n = std::min(frames.size(), kBatch);
    std::size_t len = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!frames[i].valid()) return Error{"invalid frame " + to_string(frames[i]), describe()};
      len += slcan::encode(frames[i], buf + len);
    }
    std::lock_guard lock(mutex_);
    if (options_.role == SlcanRole::adapter && !channel_open_.load()) {
      stats_.send_failures += n;
      return Error{"channel not open (the host has not sent O)", describe()};
    }
    if (auto s = write_bytes(std::string_view(buf, len)); !s) return s;
    stats_.frames_sent += n;
    frames = frames.subspan(n);
  }
  return {};
}

Status SlcanBus::write_raw(std::string_view bytes) {
  std::lock_guard lock(mutex_);
  return write_bytes(bytes);
}

bool SlcanBus::pump(Nanoseconds timeout) {
  {
    std::lock_guard lock(mutex_);
    if (failure_ || closed_) return false;
    if (auto s = flush_pending_locked(); !s) return false;
  }
  if (timeout > Nanoseconds(0)) {
    pollfd p{fd_, POLLIN, 0};
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r < 0) {
      if (errno == EINTR) return true;
      fail(Error{"poll: " + errno_text(errno), describe()});
      return false;
    }
    if (r == 0) return true;
  }
  char buf[4096];
  const ssize_t n = ::read(fd_, buf, sizeof buf);
  // A short read took everything the tty had: the next zero-timeout receive that finds no
  // parsed frame can answer "nothing" without another syscall (they are dear here).
  drained_ = n >= 0 && static_cast<std::size_t>(n) < sizeof buf;
  if (n > 0) {
    parser_.feed(std::string_view(buf, static_cast<std::size_t>(n)),
                 [this](const slcan::Event& e) { on_event(e); });
    std::lock_guard lock(mutex_);
    return !failure_;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return true;
  const std::string why =
      n == 0 ? std::string("the other end closed") : "read: " + errno_text(errno);
  std::lock_guard lock(mutex_);
  link_dead_ = true;
  if (!failure_) failure_ = Error{"link lost (" + why + ")", describe()};
  return false;
}

void SlcanBus::count_line(bool bad) {
  constexpr std::uint32_t kWindow = 100;
  const std::uint32_t word = window_pos_ / 64;
  const std::uint64_t bit = std::uint64_t{1} << (window_pos_ % 64);
  if ((window_bits_[word] & bit) != 0) --window_bad_;
  if (bad) {
    window_bits_[word] |= bit;
    ++window_bad_;
  } else {
    window_bits_[word] &= ~bit;
  }
  window_pos_ = (window_pos_ + 1) % kWindow;
  {
    std::lock_guard lock(mutex_);
    stats_.bad_lines_last_100 = window_bad_;
  }
  if (options_.role == SlcanRole::host && window_bad_ > options_.max_bad_lines) {
    fail(Error{"garbled input: " + std::to_string(window_bad_) +
                   " bad lines among the last 100 (last: \"" + last_bad_ +
                   "\"); wrong device or line speed?",
               describe()});
  }
}

void SlcanBus::on_event(const slcan::Event& e) {
  using Kind = slcan::Event::Kind;
  switch (e.kind) {
    case Kind::frame: {
      const bool adapter = options_.role == SlcanRole::adapter;
      if (adapter && !channel_open_.load()) {
        {
          std::lock_guard lock(mutex_);
          (void)write_bytes(std::string_view("\a", 1));
        }
        count_line(false);
        return;
      }
      if (rx_size_ == kRxCapacity) {
        std::lock_guard lock(mutex_);
        ++stats_.rx_overruns;
      } else {
        rx_[(rx_head_ + rx_size_) % kRxCapacity] = e.frame;
        ++rx_size_;
      }
      if (adapter) {
        std::lock_guard lock(mutex_);
        (void)write_bytes(e.frame.extended ? std::string_view("Z\r") : std::string_view("z\r"));
      }
      count_line(false);
      return;
    }
    case Kind::ok:
    case Kind::tx_ack:
      ++acks_ok_;
      count_line(false);
      return;
    case Kind::error: {
      ++acks_error_;
      {
        std::lock_guard lock(mutex_);
        ++stats_.bad_input;
      }
      last_bad_ = "<BEL>";
      count_line(true);
      return;
    }
    case Kind::text: {
      // An adapter's BEL to a command it does not know (or cannot do now) is bad input too.
      const bool refused = options_.role == SlcanRole::adapter && !on_adapter_command(e.line);
      if (refused) {
        std::lock_guard lock(mutex_);
        ++stats_.bad_input;
      }
      if (refused) last_bad_ = printable(e.line);
      count_line(refused);
      return;
    }
    case Kind::malformed: {
      {
        std::lock_guard lock(mutex_);
        ++stats_.bad_input;
        if (options_.role == SlcanRole::adapter) (void)write_bytes(std::string_view("\a", 1));
      }
      last_bad_ = printable(e.line);
      count_line(true);
      return;
    }
  }
}

bool SlcanBus::on_adapter_command(std::string_view line) {
  std::string_view reply = "\a";
  const bool open = channel_open_.load();
  const char c = line[0];
  if (c == 'S' && line.size() == 2 && line[1] >= '0' && line[1] <= '8') {
    if (!open) reply = "\r";
  } else if (c == 's' && line.size() > 1) {
    if (!open) reply = "\r";
  } else if ((c == 'O' || c == 'L') && line.size() == 1) {
    if (!open) {
      channel_open_.store(true);
      reply = "\r";
    }
  } else if (c == 'C' && line.size() == 1) {
    if (open) {
      channel_open_.store(false);
      reply = "\r";
    }
  } else if (c == 'V' && line.size() == 1) {
    reply = "V1013\r";
  } else if (c == 'N' && line.size() == 1) {
    reply = "NWHEG\r";
  } else if (c == 'F' && line.size() == 1) {
    reply = "F00\r";
  } else if (c == 'Z' && line.size() == 2 && (line[1] == '0' || line[1] == '1')) {
    reply = "\r";  // timestamps are never sent, whatever the host asks
  }
  std::lock_guard lock(mutex_);
  (void)write_bytes(reply);
  return reply != "\a";
}

Expected<std::optional<CanFrame>> SlcanBus::receive(Nanoseconds timeout) {
  const Nanoseconds deadline =
      timeout > Nanoseconds(0) ? monotonic_now() + timeout : Nanoseconds(0);
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (failure_) return *failure_;
      if (closed_) return Error{"bus closed", describe()};
    }
    if (rx_size_ == 0 && timeout <= Nanoseconds(0) && drained_) {
      drained_ = false;
      return std::optional<CanFrame>{};
    }
    if (rx_size_ == 0) {
      const Nanoseconds left =
          timeout > Nanoseconds(0) ? deadline - monotonic_now() : Nanoseconds(0);
      if (!pump(left > Nanoseconds(0) ? left : Nanoseconds(0))) {
        std::lock_guard lock(mutex_);
        if (failure_) return *failure_;
        return Error{"bus closed", describe()};
      }
    }
    if (rx_size_ > 0) {
      const CanFrame f = rx_[rx_head_];
      rx_head_ = (rx_head_ + 1) % kRxCapacity;
      --rx_size_;
      std::lock_guard lock(mutex_);
      ++stats_.frames_received;
      return std::optional<CanFrame>{f};
    }
    if (timeout <= Nanoseconds(0) || monotonic_now() >= deadline) return std::optional<CanFrame>{};
  }
}

void SlcanBus::close() noexcept {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  closed_ = true;
  if (fd_ >= 0) {
    if (options_.role == SlcanRole::host && !failure_) {
      // Leave the adapter closed, as slcand does; a best effort without waiting.
      (void)::write(fd_, "C\r", 2);
    }
    ::close(fd_);
    fd_ = -1;
  }
  if (keepalive_fd_ >= 0) {
    ::close(keepalive_fd_);
    keepalive_fd_ = -1;
  }
}

std::optional<Error> SlcanBus::error() const {
  std::lock_guard lock(mutex_);
  return failure_;
}

BusStats SlcanBus::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace wheg::hardware
