#pragma once
// Runs prepared scenarios: every trial of every scenario as one job, on J worker threads,
// as fast as the CPU allows. Each trial is the real ControlLoop over a SimBackend with its
// own World, so trials share nothing and the results do not depend on J or on the order in
// which the workers pick the jobs (each result lands in its own slot).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <wheg/engine/metrics.hpp>
#include <wheg/engine/scenario.hpp>

namespace wheg::engine {

struct TrialResult {
  int index = 0;
  std::uint64_t seed = 0;
  TrialMetrics metrics{};
  std::string error;  // the loop's fault, when the trial stopped early: the scenario fails
  // The robot drove off the terrain (the world stops it short of the heightfield's edge):
  // the trial ends there, its metrics cover what it did, and it is not a fault.
  std::string stopped;
  double simulated_s = 0.0;
  double wall_s = 0.0;            // not part of any comparison: depends on the machine
  std::filesystem::path csv;      // relative to the output folder; empty when not written
  std::vector<TracePoint> trace;  // 10 Hz, for the figures
};

struct ScenarioResult {
  const PreparedScenario* prepared = nullptr;
  std::vector<TrialResult> trials;
  ScenarioMetrics metrics{};
  std::vector<ExpectationResult> expectations;
  StaticGeometry ground{};  // of trial 0's world, for the figures
  bool passed = false;      // every trial ran to the end and every expectation holds
  double wall_s = 0.0;      // summed over its trials
};

struct RunProgress {
  std::size_t trials_done = 0;
  std::size_t trials_total = 0;
  std::size_t scenarios_done = 0;
  std::size_t scenarios_total = 0;
  std::string last_scenario;  // the scenario of the trial that just finished
};

struct RunOptions {
  int jobs = 1;
  std::filesystem::path out_dir;   // CSVs go to <out_dir>/<scenario>/trial-NN.csv; empty: none
  double control_period_s = 0.02;  // the paper's 50 Hz
  // Called after each trial, from a worker thread, one call at a time.
  std::function<void(const RunProgress&)> progress;
};

struct RunReport {
  std::vector<ScenarioResult> scenarios;  // in the order given
  int jobs = 1;
  double wall_s = 0.0;
  double simulated_s = 0.0;  // summed over every trial
  bool passed = false;
};

// `scenarios` must outlive the report (results point at them). The factory is called from
// the workers, serialised by the runner.
RunReport run_scenarios(const std::vector<PreparedScenario>& scenarios, const RunOptions& options,
                        const ControllerFactory& factory);

// One trial on the calling thread (what each worker does). `ground` receives the world's
// static geometry when not null.
TrialResult run_trial(const PreparedScenario& scenario, int index, const RunOptions& options,
                      const ControllerFactory& factory, StaticGeometry* ground);

// Metrics across the trials and the expectations, once every trial of a scenario is done.
void finish_scenario(ScenarioResult& result);

}  // namespace wheg::engine
