// One tick of the hardware loop: encode eight Set_Input_Pos targets, send them, drain what
// the boards sent since the last tick (about 16 encoder estimates and 1-2 heartbeats at
// 50 Hz) into RobotState. Over the in-memory bus, and over a pseudo-terminal speaking SLCAN.
// Target: under 50 us. Only write() + read() are timed; the emulator's work is not.

#include <benchmark/benchmark.h>
#include <poll.h>

#include <chrono>
#include <thread>

#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/hardware/slcan.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {
namespace {

using namespace std::chrono_literals;

RobotDescription robot() {
  auto r = default_robot_description();
  if (!r) std::abort();
  return *r;
}

HubTargets targets_at(int k) {
  HubTargets t{};
  for (std::size_t i = 0; i < kHubCount; ++i) {
    t.pos_rad[i] = 0.01 * k + 0.1 * static_cast<double>(i);
    t.vel_rad_s[i] = 0.5;
  }
  return t;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_TickMemoryBus(benchmark::State& state) {
  ManualClock clock(1s);
  MemoryBus bus("bench");
  auto host = bus.connect();
  auto device = bus.connect();
  OdriveEmulator emu(EmulatorConfig{}, clock.now());
  clock.set_hook([&](Nanoseconds t) { emu.step(*device, t); });
  HardwareBackend backend(robot(), *host, clock);
  if (!backend.activate()) {
    state.SkipWithError("activation failed");
    return;
  }
  RobotState rs;
  int k = 0;
  std::uint64_t frames_before = backend.counters().frames_read;
  for (auto _ : state) {
    clock.advance(20ms);  // the boards' 20 ms of traffic arrives (not timed)
    const HubTargets t = targets_at(++k);
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = backend.write(t).ok() && backend.read(rs).ok();
    state.SetIterationTime(seconds_since(t0));
    if (!ok) {
      state.SkipWithError(backend.fault_reason().c_str());
      break;
    }
    benchmark::DoNotOptimize(rs);
  }
  state.counters["frames_in_per_tick"] =
      benchmark::Counter(static_cast<double>(backend.counters().frames_read - frames_before) /
                         static_cast<double>(std::max<std::int64_t>(1, state.iterations())));
}
BENCHMARK(BM_TickMemoryBus)->UseManualTime()->Unit(benchmark::kMicrosecond)->MinTime(2.0);

void BM_TickPseudoTerminal(benchmark::State& state) {
  auto pty = open_pty_pair();
  if (!pty) {
    state.SkipWithError(pty.error().describe().c_str());
    return;
  }
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = std::move(SlcanBus::adopt(pty->master_fd, "emulator", ao)).value();
  ManualClock clock(1s);
  OdriveEmulator emu(EmulatorConfig{}, clock.now());
  // The kernel moves pty bytes asynchronously: give each emulator step a moment of real time.
  clock.set_hook([&](Nanoseconds t) {
    std::this_thread::sleep_for(100us);
    emu.step(*adapter, t);
  });
  // Handshake (C, S8, O) needs the adapter answering while the host waits.
  std::atomic<bool> handshaking{true};
  std::thread answer([&] {
    while (handshaking.load()) {
      (void)adapter->receive(1ms);
    }
  });
  auto host_or = SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{});
  handshaking.store(false);
  answer.join();
  if (!host_or) {
    state.SkipWithError(host_or.error().describe().c_str());
    return;
  }
  auto host = std::move(host_or).value();
  HardwareBackend backend(robot(), *host, clock);
  if (auto s = backend.activate(); !s) {
    state.SkipWithError(s.error().describe().c_str());
    return;
  }
  RobotState rs;
  int k = 0;
  double write_s = 0.0;
  std::uint64_t frames_before = backend.counters().frames_read;
  for (auto _ : state) {
    clock.advance(20ms);  // emulator: takes the last targets, sends 20 ms of traffic
    pollfd p{pty->slave_fd, POLLIN, 0};
    ::poll(&p, 1, 2);  // wait until it is readable (not timed)
    std::this_thread::sleep_for(50us);
    const HubTargets t = targets_at(++k);
    const auto t0 = std::chrono::steady_clock::now();
    const bool wrote = backend.write(t).ok();
    const auto t1 = std::chrono::steady_clock::now();
    const bool ok = wrote && backend.read(rs).ok();
    state.SetIterationTime(seconds_since(t0));
    write_s += std::chrono::duration<double>(t1 - t0).count();
    if (!ok) {
      state.SkipWithError(backend.fault_reason().c_str());
      break;
    }
    benchmark::DoNotOptimize(rs);
  }
  const double n = static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
  state.counters["frames_in_per_tick"] =
      benchmark::Counter(static_cast<double>(backend.counters().frames_read - frames_before) / n);
  state.counters["write_us"] = benchmark::Counter(write_s / n * 1e6);
}
BENCHMARK(BM_TickPseudoTerminal)->UseManualTime()->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// The pure part alone: eight targets encoded, eighteen received frames decoded.
void BM_CodecOnly(benchmark::State& state) {
  namespace cs = cansimple;
  std::array<CanFrame, 18> rx{};
  for (std::size_t i = 0; i < rx.size(); ++i) {
    rx[i] = cs::encode({static_cast<std::uint8_t>(0x0A + i % 8),
                        cs::EncoderEstimates{1.0f * static_cast<float>(i), 0.5f}},
                       cs::Firmware::v0_5);
  }
  for (auto _ : state) {
    for (std::uint8_t n = 0; n < 8; ++n) {
      auto f = cs::encode({static_cast<std::uint8_t>(0x0A + n), cs::SetInputPos::make(1.5, 0.2, 0)},
                          cs::Firmware::v0_5);
      benchmark::DoNotOptimize(f);
    }
    for (const auto& f : rx) {
      auto m = cs::decode(f, cs::Firmware::v0_5);
      benchmark::DoNotOptimize(m);
    }
  }
}
BENCHMARK(BM_CodecOnly)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace wheg::hardware
