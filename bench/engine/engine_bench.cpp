// Engine throughput: real-time factor of each fidelity driving uniform-2 at 1 kHz through
// the real ControlLoop + SimBackend + ConstantDrive (50 Hz), the engine's own overhead next
// to the bare collide + dWorldStep time, and the throughput of parallel workers.
//
//   build/<dir>/bench/engine/engine_bench [--benchmark_filter=...]
//
// Counters: rtf_cpu = simulated s per thread-CPU s (robust to a busy machine), rtf_wall =
// simulated s per wall s, us_step = wall us per physics step, us_model = the fidelity's own
// physics around collide + dWorldStep (the reduced model places its 60 arc shapes by the
// four-bar FK and integrates the offset), overhead_pct = everything else (controller,
// actuators, sensors, pose log, checks, bookkeeping) in % of model + collide + dWorldStep,
// outside_step_pct = everything but collide + dWorldStep in % of them.

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <thread>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/engine/constant_drive.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/sim_backend.hpp>

namespace wheg::engine {
namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Rig {
  Rig(Fidelity fidelity, const char* scene_name, AxleModel axle, bool profile)
      : robot(*default_robot_description()),
        backend(robot, scene_for(scene_name, axle), options(fidelity, profile)),
        controller(robot),
        loop(backend, controller, 0.02) {
    if (!loop.start(1)) std::abort();
    for (int i = 0; i < 25; ++i) tick(true);  // settle
  }
  static Scene scene_for(const char* name, AxleModel axle) {
    auto s = load_scene_spec(WHEG_ASSET_DIR, name);
    if (!s) std::abort();
    s.value().physics.axle = axle;
    s.value().start.height_m = 0.1;
    return *s;
  }
  static SimOptions options(Fidelity fidelity, bool profile) {
    SimOptions o;
    o.world.fidelity = fidelity;
    o.world.profile = profile;
    return o;
  }
  void tick(bool hold = false) {
    const DriveCommand cmd{hold ? 0.0 : 0.2, 0.0, 0.1, WheelMode::legged};
    if (!loop.tick(cmd)) std::abort();
  }

  RobotDescription robot;
  SimBackend backend;
  ConstantDrive controller;
  ControlLoop loop;
};

void drive(benchmark::State& state, Fidelity fidelity, const char* scene_name, AxleModel axle) {
  Rig rig(fidelity, scene_name, axle, true);
  const StepProfile p0 = rig.backend.world()->profile();
  const double t0 = rig.backend.world()->time_s();
  const double cpu0 = thread_cpu_s();
  const double wall0 = wall_s();
  for (auto _ : state) rig.tick();
  const double cpu = thread_cpu_s() - cpu0;
  const double wall = wall_s() - wall0;
  const StepProfile& p = rig.backend.world()->profile();
  const double sim = rig.backend.world()->time_s() - t0;
  const double steps = static_cast<double>(p.steps - p0.steps);
  const double bare = (p.collide_s - p0.collide_s) + (p.solve_s - p0.solve_s);
  const double model = p.model_s - p0.model_s;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["rtf_wall"] = sim / wall;
  state.counters["us_step"] = 1e6 * wall / steps;
  state.counters["us_collide"] = 1e6 * (p.collide_s - p0.collide_s) / steps;
  state.counters["us_solve"] = 1e6 * (p.solve_s - p0.solve_s) / steps;
  state.counters["us_model"] = 1e6 * model / steps;
  state.counters["overhead_pct"] = 100.0 * (wall - bare - model) / (bare + model);
  state.counters["outside_step_pct"] = 100.0 * (wall - bare) / bare;
  state.counters["contacts"] = static_cast<double>(p.contacts - p0.contacts) / steps;
}

// The defaults (automatic axle: the bushing for this robot at 1 ms), then the exact hinge.
void BM_Articulated(benchmark::State& state) {
  drive(state, Fidelity::articulated, "uniform-2", AxleModel::automatic);
}
void BM_ArticulatedHinge(benchmark::State& state) {
  drive(state, Fidelity::articulated, "uniform-2", AxleModel::hinge);
}
void BM_Reduced(benchmark::State& state) {
  drive(state, Fidelity::reduced, "uniform-2", AxleModel::automatic);
}
void BM_ArticulatedFlat(benchmark::State& state) {
  drive(state, Fidelity::articulated, "flat", AxleModel::automatic);
}
void BM_ReducedFlat(benchmark::State& state) {
  drive(state, Fidelity::reduced, "flat", AxleModel::automatic);
}

// N workers, each its own world and thread, each simulating the same run; throughput in
// simulated seconds per wall second over all workers.
void workers(benchmark::State& state, Fidelity fidelity, AxleModel axle) {
  const int n = static_cast<int>(state.range(0));
  const int ticks = fidelity == Fidelity::reduced ? 1500 : 250;
  double total_sim = 0.0;
  double total_wall = 0.0;
  double total_cpu = 0.0;
  for (auto _ : state) {
    const double w0 = wall_s();
    std::vector<std::thread> pool;
    std::vector<double> sim(static_cast<std::size_t>(n), 0.0);
    std::vector<double> cpu(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      pool.emplace_back([&, i] {
        Rig rig(fidelity, "uniform-2", axle, false);
        const double t0 = rig.backend.world()->time_s();
        const double c0 = thread_cpu_s();
        for (int k = 0; k < ticks; ++k) rig.tick();
        cpu[static_cast<std::size_t>(i)] = thread_cpu_s() - c0;
        sim[static_cast<std::size_t>(i)] = rig.backend.world()->time_s() - t0;
      });
    }
    for (auto& t : pool) t.join();
    total_wall += wall_s() - w0;
    for (std::size_t i = 0; i < sim.size(); ++i) {
      total_sim += sim[i];
      total_cpu += cpu[i];
    }
  }
  state.counters["sim_s_per_wall_s"] = total_sim / total_wall;
  // CPU each worker needs per simulated second: equal for 1 and 2 workers means the
  // workers do not slow each other (shared caches, memory), only the free cores limit.
  state.counters["cpu_s_per_sim_s"] = total_cpu / total_sim;
}

void BM_WorkersArticulated(benchmark::State& state) {
  workers(state, Fidelity::articulated, AxleModel::automatic);
}
void BM_WorkersReduced(benchmark::State& state) {
  workers(state, Fidelity::reduced, AxleModel::automatic);
}

BENCHMARK(BM_Articulated)->Iterations(500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArticulatedHinge)->Iterations(500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reduced)->Iterations(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArticulatedFlat)->Iterations(500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReducedFlat)->Iterations(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorkersArticulated)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_WorkersReduced)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace wheg::engine
