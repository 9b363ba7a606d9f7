#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>
#include <random>
#include <thread>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/recorder.hpp>
#include <wheg/engine/scenario_runner.hpp>
#include <wheg/engine/sim_backend.hpp>

namespace wheg::engine {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kFigureEvery_s = 0.05;  // 20 Hz: a step takes about 0.8 s

std::string trial_file_name(int index) {
  std::string n = std::to_string(index);
  if (n.size() < 2) n.insert(0, 2 - n.size(), '0');
  return "trial-" + n + ".csv";
}

RobotStart start_of(const PreparedScenario& p, std::uint64_t seed) {
  const StartOverride& o = p.scenario.start;
  RobotStart start = p.scene.start;
  if (o.position_m) start.position_m = *o.position_m;
  if (o.yaw_rad) start.yaw_rad = *o.yaw_rad;
  if (o.height_m) start.height_m = *o.height_m;
  if (o.collapsed) start.height_m.reset();
  if (o.random_outer_hub_rad) {
    // Its own stream as below, a different one: u in [0, 1) -> (2u - 1) a.
    std::mt19937_64 rng(seed ^ 0x5A5A5A5AFEEDF00DULL);
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      start.outer_hub_rad[w] += (2.0 * u - 1.0) * *o.random_outer_hub_rad;
    }
  }
  if (o.random_outer_hub) {
    // Its own stream, apart from the controller's phases (which use the seed itself).
    std::mt19937_64 rng(seed ^ 0xA5A5A5A5DEADBEEFULL);
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      const double step = 2.0 * std::numbers::pi / p.robot.wheels[w].n_arcs;
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      start.outer_hub_rad[w] = u * step;
    }
  }
  return start;
}

// A rough cost of a trial for ordering the jobs (longest first keeps the tail short).
double cost_of(const PreparedScenario& p) {
  return p.scenario.duration_s * (p.fidelity == Fidelity::articulated ? 4.0 : 1.0);
}

}  // namespace

TrialResult run_trial(const PreparedScenario& p, int index, const RunOptions& options,
                      const ControllerFactory& factory, StaticGeometry* ground) {
  const auto t0 = Clock::now();
  const Scenario& s = p.scenario;
  TrialResult r;
  r.index = index;
  r.seed = trial_seed(s.seed, index);

  SimOptions sim;
  sim.world.fidelity = p.fidelity;
  sim.world.seed = r.seed;
  sim.world.start = start_of(p, r.seed);
  sim.pose_rate_hz = 100.0;  // the paper's motion capture
  sim.record_poses = true;
  SimBackend backend(p.robot, p.scene, sim);

  auto made = factory(s.controller, s.params, p.robot);
  if (!made) {
    r.error = "controller: " + made.error().describe();
    return r;
  }
  Controller& controller = **made;
  ControlLoop loop(backend, controller, options.control_period_s);
  Status status = loop.start(r.seed);

  std::optional<Recorder> recorder;
  if (status && !options.out_dir.empty()) {
    r.csv = std::filesystem::path(s.name) / trial_file_name(index);
    std::vector<std::string> names(controller.state_names().begin(),
                                   controller.state_names().end());
    auto rec = Recorder::open(options.out_dir / r.csv, names);
    if (!rec) {
      r.error = "recorder: " + rec.error().describe();
      r.csv.clear();
      return r;
    }
    recorder.emplace(std::move(rec).value());
  }

  const auto ticks = static_cast<long long>(std::llround(s.duration_s / options.control_period_s));
  for (long long k = 0; k < ticks && status.ok(); ++k) {
    const double t_s = static_cast<double>(k) * options.control_period_s;
    status = loop.tick(command_at(s, t_s));
    if (status.ok() && recorder) recorder->write(loop.last(), controller.state_values());
  }
  if (!status.ok()) {
    // Leaving the terrain is an outcome of the run (a CPG that veers), not a broken run.
    if (status.error().field == "terrain.size_m") {
      r.stopped = status.error().message;
    } else {
      r.error = status.error().describe();
    }
  }
  if (recorder) {
    if (auto st = recorder->close(); !st && r.error.empty()) {
      r.error = "recorder: " + st.error().describe();
    }
  }
  if (const World* world = backend.world(); world != nullptr) {
    MetricsWindow window;
    window.from_s = s.metrics_from_s;
    window.wheel_centre_above_com_m = p.robot.wheels[0].p_body_wheel_m[2];
    window.goal = s.goal;
    window.turn = s.turn_window;
    window.climb = s.climb;
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      window.wheel_centres_body_m[w] = p.robot.wheels[w].p_body_wheel_m;
    }
    r.metrics = trial_metrics(backend.pose_trace(), world->static_geometry(), window);
    r.trace = figure_trace(backend.pose_trace(), world->static_geometry(),
                           window.wheel_centre_above_com_m, kFigureEvery_s);
    r.simulated_s = world->time_s();
    if (ground != nullptr) *ground = world->static_geometry();
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

void finish_scenario(ScenarioResult& result) {
  const Scenario& s = result.prepared->scenario;
  result.metrics = ScenarioMetrics{};
  result.metrics.trials.reserve(result.trials.size());
  bool all_ran = true;
  std::size_t crossed = 0;
  result.wall_s = 0.0;
  for (const auto& t : result.trials) {
    result.metrics.trials.push_back(t.metrics);
    all_ran = all_ran && t.error.empty();
    if (t.metrics.obstacle_crossed.value_or(false)) ++crossed;
    result.wall_s += t.wall_s;
  }
  result.metrics.final_position_variance_m2 =
      final_position_variance_m2(result.metrics.trials, s.variance);
  if (s.goal && !result.trials.empty()) {
    result.metrics.obstacle_crossed_fraction =
        static_cast<double>(crossed) / static_cast<double>(result.trials.size());
  }
  result.expectations.clear();
  bool held = true;
  for (const auto& e : s.expectations) {
    result.expectations.push_back(check(e, result.metrics));
    held = held && result.expectations.back().passed;
  }
  result.passed = all_ran && held;
}

RunReport run_scenarios(const std::vector<PreparedScenario>& scenarios, const RunOptions& options,
                        const ControllerFactory& factory) {
  const auto t0 = Clock::now();
  RunReport report;
  report.jobs = std::max(1, options.jobs);
  report.scenarios.resize(scenarios.size());
  struct Job {
    std::size_t scenario;
    int trial;
  };
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    report.scenarios[i].prepared = &scenarios[i];
    report.scenarios[i].trials.resize(static_cast<std::size_t>(scenarios[i].scenario.trials));
    for (int t = 0; t < scenarios[i].scenario.trials; ++t) jobs.push_back({i, t});
  }
  std::stable_sort(jobs.begin(), jobs.end(), [&](const Job& a, const Job& b) {
    return cost_of(scenarios[a.scenario]) > cost_of(scenarios[b.scenario]);
  });

  std::mutex factory_mutex;
  const ControllerFactory serial = [&](const std::string& name, const ControllerParams& params,
                                       const RobotDescription& robot) {
    const std::lock_guard lock(factory_mutex);
    return factory(name, params, robot);
  };
  std::mutex progress_mutex;
  std::vector<int> left(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) left[i] = scenarios[i].scenario.trials;
  RunProgress progress;
  progress.trials_total = jobs.size();
  progress.scenarios_total = scenarios.size();

  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= jobs.size()) return;
      const Job job = jobs[k];
      ScenarioResult& sr = report.scenarios[job.scenario];
      TrialResult result;
      try {
        result = run_trial(scenarios[job.scenario], job.trial, options, serial,
                           job.trial == 0 ? &sr.ground : nullptr);
      } catch (const std::exception& e) {
        result.index = job.trial;
        result.error = std::string("exception: ") + e.what();
      }
      sr.trials[static_cast<std::size_t>(job.trial)] = std::move(result);
      const std::lock_guard lock(progress_mutex);
      ++progress.trials_done;
      if (--left[job.scenario] == 0) ++progress.scenarios_done;
      progress.last_scenario = scenarios[job.scenario].scenario.name;
      if (options.progress) options.progress(progress);
    }
  };
  const std::size_t n_threads = std::min<std::size_t>(static_cast<std::size_t>(report.jobs),
                                                      std::max<std::size_t>(1, jobs.size()));
  if (n_threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(n_threads);
    for (std::size_t i = 0; i < n_threads; ++i) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }

  report.passed = true;
  for (auto& sr : report.scenarios) {
    finish_scenario(sr);
    for (const auto& t : sr.trials) report.simulated_s += t.simulated_s;
    report.passed = report.passed && sr.passed;
  }
  report.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace wheg::engine
