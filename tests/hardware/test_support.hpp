#pragma once
// Shared pieces of the hardware tests: a ramp controller, a bus wrapper that injects receive
// errors, and two rigs that put the HardwareBackend against the ODrive emulator, one over
// the in-memory bus with a ManualClock (deterministic, one thread) and one over a real
// pseudo-terminal speaking SLCAN with the real clock (emulator in its own thread).

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/hardware/slcan.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware::test {

namespace cs = cansimple;

inline RobotDescription default_robot() {
  auto r = default_robot_description();
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  return *r;
}

// Holds the hubs where they were at reset and turns every hub at a constant rate.
class RampController final : public Controller {
 public:
  explicit RampController(double rate_rad_s = 1.0) : rate_rad_s_(rate_rad_s) {}
  std::string_view name() const override { return "ramp"; }
  Status reset(std::uint64_t, const RobotState& state) override {
    for (std::size_t i = 0; i < kHubCount; ++i) start_[i] = state.hubs[i].pos_rad;
    t_s_ = 0.0;
    return {};
  }
  Status update(const ControllerInput& input, HubTargets& targets) override {
    t_s_ += input.dt_s;
    for (std::size_t i = 0; i < kHubCount; ++i) {
      targets.pos_rad[i] = start_[i] + rate_rad_s_ * t_s_;
      targets.vel_rad_s[i] = rate_rad_s_;
    }
    return {};
  }
  std::span<const std::string> state_names() const override { return {}; }
  std::span<const double> state_values() const override { return {}; }

 private:
  double rate_rad_s_;
  double t_s_ = 0.0;
  std::array<double, kHubCount> start_{};
};

// Passes everything through to an inner bus, except that receive() can be made to fail
// while send() still works: a receiver that broke (garbage, an overrun) on a live link.
class FaultyBus final : public CanBus {
 public:
  explicit FaultyBus(CanBus& inner) : inner_(inner) {}
  void break_receive(Error e) {
    std::lock_guard lock(mutex_);
    broken_ = std::move(e);
  }
  Status send(const CanFrame& f) override { return inner_.send(f); }
  Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) override {
    {
      std::lock_guard lock(mutex_);
      if (broken_) return *broken_;
    }
    return inner_.receive(timeout);
  }
  void close() noexcept override { inner_.close(); }
  std::optional<Error> error() const override {
    std::lock_guard lock(mutex_);
    if (broken_) return broken_;
    return inner_.error();
  }
  std::string describe() const override { return "faulty:" + inner_.describe(); }
  BusStats stats() const override { return inner_.stats(); }

 private:
  CanBus& inner_;
  mutable std::mutex mutex_;
  std::optional<Error> broken_;
};

// Commands of one node in the emulator's log, in arrival order.
inline std::vector<ReceivedCommand> commands_of(const OdriveEmulator& emu, std::uint8_t node) {
  std::vector<ReceivedCommand> out;
  for (const auto& c : emu.log()) {
    if (c.message.node_id == node) out.push_back(c);
  }
  return out;
}

template <typename T>
std::vector<ReceivedCommand> only(const std::vector<ReceivedCommand>& cmds) {
  std::vector<ReceivedCommand> out;
  for (const auto& c : cmds) {
    if (std::holds_alternative<T>(c.message.body)) out.push_back(c);
  }
  return out;
}

// Backend and emulator on one in-memory bus, in one thread, in step through a ManualClock.
struct MemRig {
  explicit MemRig(EmulatorConfig ec = {}, HardwareConfig hc = {})
      : bus("rig"),
        host_end(bus.connect()),
        device(bus.connect()),
        host(*host_end),
        emu(std::move(ec), clock.now()),
        backend(default_robot(), host, clock, hc) {
    clock.set_hook([this](Nanoseconds t) { emu.step(*device, t); });
  }

  double now_s() const { return ns_to_seconds(clock.now()); }

  ManualClock clock{Nanoseconds(1'000'000'000)};
  MemoryBus bus;
  std::unique_ptr<CanBus> host_end;
  std::unique_ptr<CanBus> device;
  FaultyBus host;
  OdriveEmulator emu;
  HardwareBackend backend;
};

// The emulator on a pseudo-terminal's master end (the SLCAN adapter) in its own thread, a
// host SlcanBus on the slave end; real time.
struct EmulatorOnPty {
  explicit EmulatorOnPty(EmulatorConfig ec = {}) : emu(std::move(ec), clock.now()) {
    auto pty = open_pty_pair();
    if (!pty) throw std::runtime_error(pty.error().describe());
    SlcanOptions adapter_options;
    adapter_options.role = SlcanRole::adapter;
    auto a = SlcanBus::adopt(pty->master_fd, "emulator", adapter_options);
    if (!a) throw std::runtime_error(a.error().describe());
    adapter = std::move(a).value();
    runner = std::make_unique<EmulatorRunner>(emu, *adapter, clock);
    auto h = SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{});
    if (!h) throw std::runtime_error(h.error().describe());
    host = std::move(h).value();
  }
  ~EmulatorOnPty() {
    if (runner) runner->stop();
  }
  EmulatorOnPty(const EmulatorOnPty&) = delete;
  EmulatorOnPty& operator=(const EmulatorOnPty&) = delete;

  SteadyClock clock;
  OdriveEmulator emu;
  std::unique_ptr<SlcanBus> adapter;
  std::unique_ptr<EmulatorRunner> runner;
  std::unique_ptr<SlcanBus> host;
};

// The backend on the host end of an EmulatorOnPty.
struct PtyRig : EmulatorOnPty {
  explicit PtyRig(EmulatorConfig ec = {}, HardwareConfig hc = {})
      : EmulatorOnPty(std::move(ec)),
        backend(std::make_unique<HardwareBackend>(default_robot(), *host, clock, hc)) {}
  ~PtyRig() {
    if (runner) runner->stop();  // before the backend goes, as the rig always did
  }

  std::unique_ptr<HardwareBackend> backend;
};

}  // namespace wheg::hardware::test
