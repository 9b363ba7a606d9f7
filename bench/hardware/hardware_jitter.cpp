// The 50 Hz command stream over a pseudo-terminal: the HardwareBackend paces a ControlLoop
// on the real clock and sends Set_Input_Pos over SLCAN; the emulator on the other end
// timestamps what arrives. Reports the period error of the stream as the boards see it
// (target: p99 under 1 ms) and the host's tick work time.
//
//   hardware_jitter [--seconds S] [--can slcan:PATH]
// Without --can it makes its own pty pair and runs the emulator in a thread. With --can it
// drives an emulator (or robot!) that is already there, e.g. `wheg odrive-emu --can slcan:pty`,
// and reports the host side only.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <wheg/core/controller.hpp>
#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/hardware/hardware_backend.hpp>
#include <wheg/hardware/odrive_emulator.hpp>
#include <wheg/hardware/realtime.hpp>
#include <wheg/hardware/slcan.hpp>
#include <wheg/robot/robot_description.hpp>

namespace {

using namespace wheg;
using namespace wheg::hardware;

class Ramp final : public Controller {
 public:
  std::string_view name() const override { return "ramp"; }
  Status reset(std::uint64_t, const RobotState& s) override {
    for (std::size_t i = 0; i < kHubCount; ++i) start_[i] = s.hubs[i].pos_rad;
    t_ = 0.0;
    return {};
  }
  Status update(const ControllerInput& in, HubTargets& out) override {
    t_ += in.dt_s;
    for (std::size_t i = 0; i < kHubCount; ++i) {
      out.pos_rad[i] = start_[i] + 0.5 * std::sin(t_);
      out.vel_rad_s[i] = 0.5 * std::cos(t_);
    }
    return {};
  }
  std::span<const std::string> state_names() const override { return {}; }
  std::span<const double> state_values() const override { return {}; }

 private:
  std::array<double, kHubCount> start_{};
  double t_ = 0.0;
};

struct Stats {
  double p50 = 0, p99 = 0, max = 0, mean = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  s.p50 = at(0.50);
  s.p99 = at(0.99);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

void print(const char* what, const Stats& s, double scale, const char* unit) {
  std::printf("%-44s p50 %7.1f  p99 %7.1f  max %7.1f  mean %7.1f %s\n", what, s.p50 * scale,
              s.p99 * scale, s.max * scale, s.mean * scale, unit);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  std::string can;
  int rt_priority = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--can") == 0 && i + 1 < argc) {
      can = argv[++i];
    } else if (std::strcmp(argv[i], "--rt") == 0 && i + 1 < argc) {
      rt_priority = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: hardware_jitter [--seconds S] [--can slcan:PATH] [--rt PRIORITY]\n"
                   "  --rt P  run the loop (and the emulator thread) SCHED_FIFO at priority P,\n"
                   "          as the robot's computer should; 0 (default): normal scheduling\n");
      return 2;
    }
  }
  if (!(seconds > 0.5)) seconds = 0.5;
  const double period_s = 0.02;

  auto robot = default_robot_description();
  if (!robot) return 1;
  SteadyClock clock;
  std::unique_ptr<OdriveEmulator> emu;
  std::unique_ptr<SlcanBus> adapter;
  std::unique_ptr<EmulatorRunner> runner;
  std::unique_ptr<CanBus> host;

  if (can.empty()) {
    auto pty = open_pty_pair();
    if (!pty) {
      std::fprintf(stderr, "%s\n", pty.error().describe().c_str());
      return 1;
    }
    EmulatorConfig ec;
    ec.log_capacity = static_cast<std::size_t>(seconds * 50 * 8 + 1000);
    emu = std::make_unique<OdriveEmulator>(ec, clock.now());
    SlcanOptions ao;
    ao.role = SlcanRole::adapter;
    adapter = std::move(SlcanBus::adopt(pty->master_fd, "emulator", ao)).value();
    runner = std::make_unique<EmulatorRunner>(*emu, *adapter, clock);
    auto h = SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{});
    if (!h) {
      std::fprintf(stderr, "%s\n", h.error().describe().c_str());
      return 1;
    }
    host = std::move(h).value();
  } else {
    auto spec = parse_bus_spec(can);
    if (!spec) {
      std::fprintf(stderr, "%s\n", spec.error().describe().c_str());
      return 2;
    }
    auto h = open_bus(*spec, BusOpenOptions{});
    if (!h) {
      std::fprintf(stderr, "%s\n", h.error().describe().c_str());
      return 1;
    }
    host = std::move(h).value();
  }

  std::string sched = "normal scheduling";
  if (rt_priority > 0) {
    auto s = make_this_thread_realtime(rt_priority);
    if (s && runner) s = make_thread_realtime(runner->native_handle(), rt_priority);
    if (s) s = lock_memory();
    if (!s) {
      std::fprintf(stderr, "--rt: %s\n", s.error().describe().c_str());
      return 1;
    }
    sched = "SCHED_FIFO " + std::to_string(rt_priority) + ", memory locked";
  }

  HardwareBackend backend(*robot, *host, clock);
  Ramp controller;
  // The loop's cycle spelled out (as ControlLoop::tick does) so that the work and the
  // wake-up can be timed apart.
  RobotState state;
  if (auto s = backend.activate(); !s) {
    std::fprintf(stderr, "activate: %s\n", s.error().describe().c_str());
    return 1;
  }
  if (!backend.read(state) || !controller.reset(1, state)) return 1;
  const int ticks = static_cast<int>(seconds / period_s);
  std::vector<double> work_s;
  std::vector<double> wake_error_s;
  work_s.reserve(static_cast<std::size_t>(ticks));
  wake_error_s.reserve(static_cast<std::size_t>(ticks));
  Nanoseconds last_wake = clock.now();
  for (int k = 0; k < ticks; ++k) {
    const Nanoseconds t0 = clock.now();
    if (k > 0) wake_error_s.push_back(std::abs(ns_to_seconds(t0 - last_wake) - period_s));
    last_wake = t0;
    HubTargets targets;
    Status s = backend.read(state);
    if (s) s = controller.update(ControllerInput{period_s, DriveCommand{}, state}, targets);
    if (s) s = backend.write(targets);
    work_s.push_back(ns_to_seconds(clock.now() - t0));
    if (s) s = backend.advance(period_s);
    if (!s) {
      std::fprintf(stderr, "tick %d: %s\n", k, s.error().describe().c_str());
      backend.stop();
      return 1;
    }
  }
  backend.stop();

  std::printf("hardware_jitter: %d ticks at 50 Hz over %s (%s; %s)\n", ticks,
              host->describe().c_str(), can.empty() ? "own pty + emulator thread" : "external peer",
              sched.c_str());
  print("host tick period error |t_k - t_(k-1) - 20 ms|", stats_of(wake_error_s), 1e6, "us");
  print("host work per tick (read+update+write)", stats_of(work_s), 1e6, "us");
  int verdict = 0;
  if (runner) {
    runner->stop();
    std::vector<double> period_error_s;
    std::vector<ReceivedCommand> pos;
    for (const auto& c : emu->log()) {
      if (c.message.node_id == 0x0A &&
          std::holds_alternative<cansimple::SetInputPos>(c.message.body)) {
        pos.push_back(c);
      }
    }
    for (std::size_t k = 2; k < pos.size(); ++k) {
      period_error_s.push_back(std::abs(ns_to_seconds(pos[k].t - pos[k - 1].t) - period_s));
    }
    const Stats st = stats_of(period_error_s);
    print("boards' Set_Input_Pos period error (0x0A)", st, 1e6, "us");
    std::printf("  %zu targets received by axis 0x0A; p99 %s the 1 ms target\n", pos.size(),
                st.p99 < 1e-3 ? "meets" : "MISSES");
    verdict = st.p99 < 1e-3 ? 0 : 1;
  }
  const auto& c = backend.counters();
  std::printf("  backend: %llu ticks, %llu overruns, %llu frames read, %llu decode errors\n",
              static_cast<unsigned long long>(c.ticks), static_cast<unsigned long long>(c.overruns),
              static_cast<unsigned long long>(c.frames_read),
              static_cast<unsigned long long>(c.decode_errors));
  return verdict;
}
