#pragma once
// The measures of the paper's Section IV, per trial and across the trials of a scenario
// (Tables III and IV), and the expectations a scenario states about them. Pure functions
// of the 100 Hz pose trace and the static geometry: no world, no files.
//
// Frames: a trial's "start frame" has its origin at the chassis position of the first pose
// sample (t = 0) and its x axis along the chassis heading then, so final_x_m is the
// distance covered forward and final_y_m the drift to the left.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/engine/geometry.hpp>
#include <wheg/engine/sensors.hpp>
#include <wheg/engine/turn_climb_metrics.hpp>

namespace wheg::engine {

// Where an obstacle counts as crossed: the chassis ends the trial at x >= x_m in the start
// frame (and, when set, within |y| <= y_max_m of the start line).
struct CrossingGoal {
  double x_m = 1.0;
  std::optional<double> y_max_m;
  bool operator==(const CrossingGoal&) const = default;
};

struct MetricsWindow {
  double from_s = 1.0;                    // statistics over samples with t >= from_s
  double wheel_centre_above_com_m = 0.0;  // lifts the chassis to the wheel-centre plane
  std::optional<CrossingGoal> goal;
  std::optional<TurnWindow> turn;       // enables the turn_* metrics
  std::optional<ClimbBlock> climb;      // enables the climb_* metrics
  WheelCentres wheel_centres_body_m{};  // for climb: the robot's wheel centres
};

// One trial. NaN where a value is undefined (y_over_x when the robot did not move forward).
struct TrialMetrics {
  std::size_t samples = 0;
  double height_mean_m = 0.0;  // wheel-centre plane above the ground under the chassis
  double height_sd_m = 0.0;
  double speed_mean_m_s = 0.0;  // distance along the heading at from_s / time (run_stats)
  double path_speed_m_s = 0.0;  // horizontal path length / time, over the same window
  double final_x_m = 0.0;       // start frame
  double final_y_m = 0.0;
  double y_over_x = 0.0;                 // final_y_m / final_x_m (Table III, "100 % Y/X" / 100)
  double yaw_change_rad = 0.0;           // unwrapped heading change over the whole trial
  std::optional<bool> obstacle_crossed;  // only with a goal
  TurnMetrics turn;                      // NaN without a turn window
  ClimbMetrics climb;                    // NaN without a climb block
};

TrialMetrics trial_metrics(const std::vector<PoseSample>& poses, const StaticGeometry& ground,
                           const MetricsWindow& window);

// A downsampled trace for figures: start-frame-free world positions and the height.
struct TracePoint {
  double t_s = 0.0;
  double x_m = 0.0;  // world frame
  double y_m = 0.0;
  double height_m = 0.0;  // as in TrialMetrics::height_mean_m
};
std::vector<TracePoint> figure_trace(const std::vector<PoseSample>& poses,
                                     const StaticGeometry& ground, double wheel_centre_above_com_m,
                                     double every_s);

// How a scenario measures the spread of its trials' end points (Table IV's footnote).
//   about_y0:   mean of final_y^2, the variance about the commanded line y = 0 (straight);
//   about_mean: mean squared distance of the end points from their mean (turns).
enum class VarianceReference { about_y0, about_mean };
std::string_view to_string(VarianceReference reference);

double final_position_variance_m2(const std::vector<TrialMetrics>& trials,
                                  VarianceReference reference);

// Mean, standard deviation (population), min and max of one per-trial number over the trials
// where it is finite; count says how many.
struct Spread {
  std::size_t count = 0;
  double mean = 0.0;
  double sd = 0.0;
  double min = 0.0;
  double max = 0.0;
};
Spread spread(const std::vector<double>& values);

// ---------------------------------------------------------------------------------------
// Metric names, as used in scenario files, summary.json and expectations.

enum class MetricKind {
  per_trial_number,   // one number per trial; a scenario reports its spread
  per_trial_boolean,  // obstacle_crossed
  scenario_number,    // final_position_variance_m2, obstacle_crossed_fraction
};

struct MetricInfo {
  std::string_view name;
  MetricKind kind;
  std::string_view unit;
  std::string_view description;
};

// Every metric there is, in report order.
const std::vector<MetricInfo>& metric_catalogue();
const MetricInfo* find_metric(std::string_view name);

// A per-trial number by name (NaN for an unknown name or an undefined value).
double trial_number(const TrialMetrics& m, std::string_view name);

// ---------------------------------------------------------------------------------------
// Expectations: `"height_sd_m": {"max": 0.01}`.

// Which value of a per-trial metric is compared: the mean over trials (default), the
// smallest, the largest, or every trial on its own. Booleans: all (default) or any trial.
enum class Aggregate { mean, min, max, each, all, any };
std::string_view to_string(Aggregate aggregate);

struct Expectation {
  std::string metric;
  Aggregate of = Aggregate::mean;
  std::optional<double> min;
  std::optional<double> max;
  std::optional<bool> equals;  // booleans
  std::string path;            // JSON path in the scenario file, for messages
  std::string why;             // optional justification from the file
  bool operator==(const Expectation&) const = default;
};

struct ExpectationResult {
  Expectation expectation;
  bool passed = false;
  double value = 0.0;   // the compared value (booleans: 1 or 0; each: the worst trial)
  std::string message;  // "height_sd_m (mean of 12 trials) = 0.0123 > max 0.01"
};

// Everything an expectation can look at.
struct ScenarioMetrics {
  std::vector<TrialMetrics> trials;
  double final_position_variance_m2 = 0.0;
  std::optional<double> obstacle_crossed_fraction;
};

ExpectationResult check(const Expectation& expectation, const ScenarioMetrics& metrics);

}  // namespace wheg::engine
