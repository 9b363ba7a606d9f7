// One update() of each built-in controller through the host (plugin call, checks, copy
// out), at the paper's 50 Hz tick in steady legged walking. Target: under 2 us.

#include <benchmark/benchmark.h>

#include <wheg/controllers/host.hpp>

namespace {

void update_one(benchmark::State& bench, const char* name, wheg::DriveCommand command) {
  using namespace wheg;
  static const auto registry = controllers::Registry::scan({WHEG_PLUGIN_DIR});
  const auto robot = default_robot_description();
  auto controller = registry.create(name, *robot);
  if (!controller) {
    bench.SkipWithError(controller.error().describe().c_str());
    return;
  }
  Controller& c = **controller;
  RobotState state;
  if (!c.reset(1, state)) {
    bench.SkipWithError("reset failed");
    return;
  }
  HubTargets targets;
  // Settle first so that the measured tick is a steady one.
  for (int k = 0; k < 500; ++k) {
    if (!c.update({0.02, command, state}, targets)) {
      bench.SkipWithError("update failed");
      return;
    }
    for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h].pos_rad = targets.pos_rad[h];
  }
  for (auto _ : bench) {
    const Status s = c.update({0.02, command, state}, targets);
    benchmark::DoNotOptimize(targets);
    if (!s) {
      bench.SkipWithError(s.error().describe().c_str());
      break;
    }
    for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h].pos_rad = targets.pos_rad[h];
  }
}

const wheg::DriveCommand kStraight{0.15, 0.0, 0.10, wheg::WheelMode::legged};
const wheg::DriveCommand kTurn{0.15, 0.15, 0.10, wheg::WheelMode::legged};

void BM_direct(benchmark::State& s) {
  update_one(s, "direct", kTurn);
}
void BM_kuramoto(benchmark::State& s) {
  update_one(s, "kuramoto", kTurn);
}
void BM_hopf(benchmark::State& s) {
  update_one(s, "hopf", kTurn);
}
void BM_vanderpol(benchmark::State& s) {
  update_one(s, "vanderpol", kStraight);
}

BENCHMARK(BM_direct);
BENCHMARK(BM_kuramoto);
BENCHMARK(BM_hopf);
BENCHMARK(BM_vanderpol);

}  // namespace
