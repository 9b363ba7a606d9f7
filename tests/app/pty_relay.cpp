#include "pty_relay.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <stdexcept>

namespace wheg::app::testing {
namespace {

hardware::PtyPair make_pair() {
  auto pair = hardware::open_pty_pair();
  if (!pair) throw std::runtime_error(pair.error().describe());
  const int flags = ::fcntl(pair->master_fd, F_GETFL);
  ::fcntl(pair->master_fd, F_SETFL, flags | O_NONBLOCK);
  return *pair;
}

// Best effort: a full buffer drops bytes (as a serial line does when nobody listens).
void write_some(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w <= 0) return;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

PtyRelay::PtyRelay() : emulator_(make_pair()), host_(make_pair()) {
  thread_ = std::thread([this] { run(); });
}

PtyRelay::~PtyRelay() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  for (int fd : {emulator_.master_fd, emulator_.slave_fd, host_.master_fd, host_.slave_fd}) {
    if (fd >= 0) ::close(fd);
  }
}

void PtyRelay::open_emulator_channel() {
  write_some(emulator_.master_fd, "O\r", 2);
}

std::vector<HostFrame> PtyRelay::host_frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}

void PtyRelay::from_host(const char* data, std::size_t n) {
  const auto now = std::chrono::steady_clock::now();
  parser_.feed(std::string_view(data, n), [&](const hardware::slcan::Event& e) {
    if (e.kind != hardware::slcan::Event::Kind::frame) return;
    auto m = hardware::cansimple::decode(e.frame, hardware::cansimple::Firmware::v0_5);
    if (!m) return;
    std::lock_guard lock(mutex_);
    frames_.push_back({now, *m});
  });
  if (forward_.load()) write_some(emulator_.master_fd, data, n);
}

void PtyRelay::run() {
  char buf[4096];
  while (!stop_.load()) {
    pollfd fds[2] = {{host_.master_fd, POLLIN, 0}, {emulator_.master_fd, POLLIN, 0}};
    if (::poll(fds, 2, 10) <= 0) continue;
    if ((fds[0].revents & POLLIN) != 0) {
      const ssize_t n = ::read(host_.master_fd, buf, sizeof buf);
      if (n > 0) from_host(buf, static_cast<std::size_t>(n));
    }
    if ((fds[1].revents & POLLIN) != 0) {
      const ssize_t n = ::read(emulator_.master_fd, buf, sizeof buf);
      if (n > 0) write_some(host_.master_fd, buf, static_cast<std::size_t>(n));
    }
    // The test holds both slaves open, so a master never hangs up; anything else is a bug.
    if (((fds[0].revents | fds[1].revents) & (POLLHUP | POLLERR)) != 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
}

}  // namespace wheg::app::testing
