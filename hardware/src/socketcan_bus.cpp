#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include <wheg/hardware/socketcan_bus.hpp>

namespace wheg::hardware {
namespace {

std::string errno_text(int err) {
  return std::string(std::strerror(err));
}

class SocketCanBusImpl final : public CanBus {
 public:
  SocketCanBusImpl(int fd, std::string interface) : fd_(fd), interface_(std::move(interface)) {}
  ~SocketCanBusImpl() override { close(); }

  Status send(const CanFrame& frame) override {
    if (!frame.valid()) return Error{"invalid frame " + to_string(frame), describe()};
    can_frame raw{};
    raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.rtr ? CAN_RTR_FLAG : 0u);
    raw.can_dlc = frame.dlc;
    std::memcpy(raw.data, frame.data.data(), kCanMaxDlc);
    std::lock_guard lock(mutex_);
    if (failure_) return *failure_;
    if (fd_ < 0) return Error{"bus closed", describe()};
    const ssize_t n = ::write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      ++stats_.frames_sent;
      return {};
    }
    const int err = n < 0 ? errno : EIO;
    ++stats_.send_failures;
    if (err == ENOBUFS || err == EAGAIN) {
      return Error{"transmit queue full (is anything acknowledging frames on the bus?)",
                   describe()};
    }
    if (err == ENETDOWN)
      failure_ = Error{"interface is down", describe()};
    else
      failure_ = Error{"write: " + errno_text(err), describe()};
    return *failure_;
  }

  Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) override {
    {
      std::lock_guard lock(mutex_);
      if (failure_) return *failure_;
      if (fd_ < 0) return Error{"bus closed", describe()};
    }
    for (;;) {
      if (timeout > Nanoseconds(0)) {
        pollfd p{fd_, POLLIN, 0};
        timespec ts{};
        ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
        ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
        const int r = ppoll(&p, 1, &ts, nullptr);
        if (r == 0) return std::optional<CanFrame>{};
        if (r < 0 && errno == EINTR) return std::optional<CanFrame>{};
      }
      can_frame raw{};
      const ssize_t n = ::read(fd_, &raw, sizeof raw);
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
        return std::optional<CanFrame>{};
      }
      std::lock_guard lock(mutex_);
      if (n != static_cast<ssize_t>(sizeof raw)) {
        const int err = n < 0 ? errno : EIO;
        failure_ =
            Error{err == ENETDOWN ? std::string("interface is down") : "read: " + errno_text(err),
                  describe()};
        return *failure_;
      }
      if ((raw.can_id & CAN_ERR_FLAG) != 0) {
        if ((raw.can_id & CAN_ERR_BUSOFF) != 0) {
          failure_ = Error{"controller is bus-off (wiring, termination or bit rate?)", describe()};
          return *failure_;
        }
        if ((raw.can_id & CAN_ERR_CRTL) != 0 && (raw.data[1] & CAN_ERR_CRTL_RX_OVERFLOW) != 0) {
          ++stats_.rx_overruns;
        } else {
          ++stats_.bad_input;
        }
        timeout = Nanoseconds(0);
        continue;  // error frames other than bus-off are counted, not delivered
      }
      CanFrame f;
      f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
      f.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
      f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      f.dlc = raw.can_dlc > kCanMaxDlc ? kCanMaxDlc : raw.can_dlc;
      if (!f.rtr) std::memcpy(f.data.data(), raw.data, f.dlc);
      ++stats_.frames_received;
      return std::optional<CanFrame>{f};
    }
  }

  void close() noexcept override {
    std::lock_guard lock(mutex_);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  std::optional<Error> error() const override {
    std::lock_guard lock(mutex_);
    return failure_;
  }

  std::string describe() const override { return "socketcan:" + interface_; }

  BusStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  int fd_;
  std::string interface_;
  mutable std::mutex mutex_;
  std::optional<Error> failure_;
  BusStats stats_{};
};

}  // namespace

Expected<std::unique_ptr<CanBus>> open_socketcan(const std::string& interface) {
  const std::string field = "socketcan:" + interface;
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return Error{"interface name must be 1 to " + std::to_string(IFNAMSIZ - 1) + " characters",
                 field};
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      return Error{"this kernel has no CAN support (socket(PF_CAN): " + errno_text(err) +
                       "); load the can and can_raw modules, or use a USB adapter with slcan:PATH",
                   field};
    }
    return Error{"socket(PF_CAN): " + errno_text(err), field};
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const int err = errno;
    ::close(fd);
    return Error{"no such CAN interface (" + errno_text(err) +
                     "); list them with: ip -details link show type can",
                 field};
  }
  const can_err_mask_t err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_PROT;
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    return Error{"bind: " + errno_text(err) + " (is it up? ip link set " + interface +
                     " up type can bitrate 1000000)",
                 field};
  }
  return std::unique_ptr<CanBus>(std::make_unique<SocketCanBusImpl>(fd, interface));
}

}  // namespace wheg::hardware
