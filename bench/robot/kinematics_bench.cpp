// Kinematics called inside a controller tick: extension_for_height (when h changes),
// arc_fk (reduced-fidelity arcs, every physics step) and arc_ik.

#include <benchmark/benchmark.h>

#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_description.hpp>

namespace {

const wheg::FourBar& four_bar() {
  static const wheg::FourBar fb = wheg::default_robot_description()->wheels[0].four_bar;
  return fb;
}

void BM_ExtensionForHeight(benchmark::State& state) {
  double h = 0.06;
  for (auto _ : state) {
    auto x = wheg::kin::extension_for_height(four_bar(), 5, h);
    benchmark::DoNotOptimize(x);
    h = h > 0.105 ? 0.06 : h + 1e-4;
  }
}
BENCHMARK(BM_ExtensionForHeight);

void BM_ArcFk(benchmark::State& state) {
  double e = 0.2;
  for (auto _ : state) {
    auto joints = wheg::kin::arc_fk(four_bar(), {0.1, 0.1 + e});
    benchmark::DoNotOptimize(joints);
    e = e > 1.0 ? 0.2 : e + 1e-3;
  }
}
BENCHMARK(BM_ArcFk);

void BM_ArcIk(benchmark::State& state) {
  double y = -0.05;
  for (auto _ : state) {
    auto hubs = wheg::kin::arc_ik(four_bar(), {0.01, y});
    benchmark::DoNotOptimize(hubs);
    y = y < -0.12 ? -0.05 : y - 1e-4;
  }
}
BENCHMARK(BM_ArcIk);

}  // namespace
