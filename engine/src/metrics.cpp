#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/metrics.hpp>
#include <wheg/engine/run_stats.hpp>

namespace wheg::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Below this forward distance y / x says nothing (turning in place, a robot that stalled).
constexpr double kMinForward_m = 0.01;

double height_of(const PoseSample& p, const StaticGeometry& ground, double above_com_m) {
  const auto& pos = p.pose.p_world_body_m;
  const Vec3 up = math::rotate(p.pose.q_world_body, {0.0, 0.0, above_com_m});
  return pos[2] + up[2] - ground.ground_height_at(pos[0], pos[1]);
}

std::string format(double x) {
  std::ostringstream out;
  out.precision(4);
  out << x;
  return out.str();
}

}  // namespace

TrialMetrics trial_metrics(const std::vector<PoseSample>& poses, const StaticGeometry& ground,
                           const MetricsWindow& window) {
  TrialMetrics m;
  m.y_over_x = kNaN;
  if (poses.empty()) return m;
  // Height and forward speed exactly as the engine's run statistics define them.
  const RunStats stats = run_stats(poses, ground, window.wheel_centre_above_com_m, window.from_s);
  m.samples = stats.samples;
  m.height_mean_m = stats.height_mean_m;
  m.height_sd_m = stats.height_sd_m;
  m.speed_mean_m_s = stats.speed_mean_m_s;

  double path_m = 0.0;
  const PoseSample* prev = nullptr;
  for (const auto& p : poses) {
    if (p.t_s < window.from_s) continue;
    if (prev != nullptr) {
      const double dx = p.pose.p_world_body_m[0] - prev->pose.p_world_body_m[0];
      const double dy = p.pose.p_world_body_m[1] - prev->pose.p_world_body_m[1];
      path_m += std::hypot(dx, dy);
    }
    prev = &p;
  }
  m.path_speed_m_s = stats.duration_s > 0.0 ? path_m / stats.duration_s : 0.0;

  const BodyPose& first = poses.front().pose;
  const BodyPose& last = poses.back().pose;
  const double yaw0 = math::yaw_rad(first.q_world_body);
  const double dx = last.p_world_body_m[0] - first.p_world_body_m[0];
  const double dy = last.p_world_body_m[1] - first.p_world_body_m[1];
  m.final_x_m = std::cos(yaw0) * dx + std::sin(yaw0) * dy;
  m.final_y_m = -std::sin(yaw0) * dx + std::cos(yaw0) * dy;
  m.y_over_x = m.final_x_m > kMinForward_m ? m.final_y_m / m.final_x_m : kNaN;

  double yaw_prev = yaw0;
  double turned = 0.0;
  for (const auto& p : poses) {
    const double yaw = math::yaw_rad(p.pose.q_world_body);
    double d = yaw - yaw_prev;
    d -= 2.0 * std::numbers::pi * std::round(d / (2.0 * std::numbers::pi));
    turned += d;
    yaw_prev = yaw;
  }
  m.yaw_change_rad = turned;

  if (window.goal) {
    const bool far_enough = m.final_x_m >= window.goal->x_m;
    const bool on_line = !window.goal->y_max_m || std::fabs(m.final_y_m) <= *window.goal->y_max_m;
    m.obstacle_crossed = far_enough && on_line;
  }
  if (window.turn) m.turn = turn_metrics(poses, *window.turn);
  if (window.climb) m.climb = climb_metrics(poses, window.wheel_centres_body_m, *window.climb);
  return m;
}

std::vector<TracePoint> figure_trace(const std::vector<PoseSample>& poses,
                                     const StaticGeometry& ground, double wheel_centre_above_com_m,
                                     double every_s) {
  std::vector<TracePoint> out;
  double next_s = -1.0;
  for (const auto& p : poses) {
    if (p.t_s + 1e-9 < next_s && &p != &poses.back()) continue;
    out.push_back({p.t_s, p.pose.p_world_body_m[0], p.pose.p_world_body_m[1],
                   height_of(p, ground, wheel_centre_above_com_m)});
    next_s = p.t_s + every_s;
  }
  return out;
}

std::string_view to_string(VarianceReference reference) {
  return reference == VarianceReference::about_y0 ? "about_y0" : "about_mean";
}

double final_position_variance_m2(const std::vector<TrialMetrics>& trials,
                                  VarianceReference reference) {
  if (trials.empty()) return 0.0;
  const double n = static_cast<double>(trials.size());
  if (reference == VarianceReference::about_y0) {
    double sum = 0.0;
    for (const auto& t : trials) sum += t.final_y_m * t.final_y_m;
    return sum / n;
  }
  double mx = 0.0;
  double my = 0.0;
  for (const auto& t : trials) {
    mx += t.final_x_m;
    my += t.final_y_m;
  }
  mx /= n;
  my /= n;
  double sum = 0.0;
  for (const auto& t : trials) {
    sum += (t.final_x_m - mx) * (t.final_x_m - mx) + (t.final_y_m - my) * (t.final_y_m - my);
  }
  return sum / n;
}

Spread spread(const std::vector<double>& values) {
  Spread s;
  double sum = 0.0;
  s.min = std::numeric_limits<double>::infinity();
  s.max = -std::numeric_limits<double>::infinity();
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++s.count;
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  if (s.count == 0) return Spread{0, kNaN, kNaN, kNaN, kNaN};
  s.mean = sum / static_cast<double>(s.count);
  double sq = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) sq += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(sq / static_cast<double>(s.count));
  return s;
}

const std::vector<MetricInfo>& metric_catalogue() {
  static const std::vector<MetricInfo> kMetrics = {
      {"height_mean_m", MetricKind::per_trial_number, "m",
       "mean wheel-centre height above the ground under the chassis"},
      {"height_sd_m", MetricKind::per_trial_number, "m", "standard deviation of that height"},
      {"speed_mean_m_s", MetricKind::per_trial_number, "m/s",
       "distance along the heading at the window start / window length"},
      {"path_speed_m_s", MetricKind::per_trial_number, "m/s",
       "horizontal path length / window length"},
      {"final_x_m", MetricKind::per_trial_number, "m", "end point, forward in the start frame"},
      {"final_y_m", MetricKind::per_trial_number, "m", "end point, left in the start frame"},
      {"y_over_x", MetricKind::per_trial_number, "1", "final_y_m / final_x_m"},
      {"yaw_change_rad", MetricKind::per_trial_number, "rad",
       "heading change over the trial, counter-clockwise positive"},
      {"turn_yaw_rate_rad_s", MetricKind::per_trial_number, "rad/s",
       "least-squares slope of the unwrapped yaw over the turn window, counter-clockwise "
       "positive"},
      {"turn_path_speed_m_s", MetricKind::per_trial_number, "m/s",
       "sum of the (x, y) chords between samples 0.25 s apart over the turn window / its length"},
      {"turn_radius_m", MetricKind::per_trial_number, "m",
       "turn_path_speed_m_s / abs(turn_yaw_rate_rad_s)"},
      {"climb_start_s", MetricKind::per_trial_number, "s",
       "first sample with the chassis nose-up >= 0.1 rad"},
      {"climb_on_top_s", MetricKind::per_trial_number, "s",
       "first sample after the climb start from which, for 0.5 s, every wheel centre is past "
       "the near face and >= 0.065 m above the top"},
      {"climb_duration_s", MetricKind::per_trial_number, "s", "climb_on_top_s - climb_start_s"},
      {"climb_max_nose_up_rad", MetricKind::per_trial_number, "rad",
       "largest nose-up from the start to the end of the on-top window"},
      {"climb_speed_on_top_m_s", MetricKind::per_trial_number, "m/s",
       "least-squares slope of the chassis x over the on-top window"},
      {"climb_wheel_height_above_top_m", MetricKind::per_trial_number, "m",
       "mean over the on-top window of the wheel centres' mean z minus the top"},
      {"obstacle_crossed", MetricKind::per_trial_boolean, "-",
       "the chassis ended past the scenario's goal"},
      {"final_position_variance_m2", MetricKind::scenario_number, "m^2",
       "spread of the end points over the trials (about y = 0 or about their mean)"},
      {"obstacle_crossed_fraction", MetricKind::scenario_number, "1",
       "fraction of the trials that crossed"},
  };
  return kMetrics;
}

const MetricInfo* find_metric(std::string_view name) {
  for (const auto& m : metric_catalogue()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

double trial_number(const TrialMetrics& m, std::string_view name) {
  if (name == "height_mean_m") return m.height_mean_m;
  if (name == "height_sd_m") return m.height_sd_m;
  if (name == "speed_mean_m_s") return m.speed_mean_m_s;
  if (name == "path_speed_m_s") return m.path_speed_m_s;
  if (name == "final_x_m") return m.final_x_m;
  if (name == "final_y_m") return m.final_y_m;
  if (name == "y_over_x") return m.y_over_x;
  if (name == "yaw_change_rad") return m.yaw_change_rad;
  if (name == "turn_yaw_rate_rad_s") return m.turn.yaw_rate_rad_s;
  if (name == "turn_path_speed_m_s") return m.turn.path_speed_m_s;
  if (name == "turn_radius_m") return m.turn.radius_m;
  if (name == "climb_start_s") return m.climb.start_s;
  if (name == "climb_on_top_s") return m.climb.on_top_s;
  if (name == "climb_duration_s") return m.climb.duration_s;
  if (name == "climb_max_nose_up_rad") return m.climb.max_nose_up_rad;
  if (name == "climb_speed_on_top_m_s") return m.climb.speed_on_top_m_s;
  if (name == "climb_wheel_height_above_top_m") return m.climb.wheel_height_above_top_m;
  return kNaN;
}

std::string_view to_string(Aggregate aggregate) {
  switch (aggregate) {
    case Aggregate::mean:
      return "mean";
    case Aggregate::min:
      return "min";
    case Aggregate::max:
      return "max";
    case Aggregate::each:
      return "each";
    case Aggregate::all:
      return "all";
    case Aggregate::any:
      return "any";
  }
  return "mean";
}

ExpectationResult check(const Expectation& e, const ScenarioMetrics& metrics) {
  ExpectationResult r;
  r.expectation = e;
  const MetricInfo* info = find_metric(e.metric);
  if (info == nullptr) {
    r.message = e.metric + ": unknown metric";
    return r;
  }
  const std::size_t n = metrics.trials.size();
  const std::string of_trials = " of " + std::to_string(n) + " trial" + (n == 1 ? "" : "s");

  if (info->kind == MetricKind::per_trial_boolean) {
    std::size_t yes = 0;
    std::size_t defined = 0;
    for (const auto& t : metrics.trials) {
      if (!t.obstacle_crossed) continue;
      ++defined;
      if (*t.obstacle_crossed) ++yes;
    }
    const bool want = e.equals.value_or(true);
    const bool any = e.of == Aggregate::any;
    const bool value = defined > 0 && (any ? yes > 0 : yes == defined);
    r.value = value ? 1.0 : 0.0;
    r.passed = defined == n && n > 0 && value == want;
    r.message = e.metric + " (" + std::string(to_string(e.of)) + of_trials + ", " +
                std::to_string(yes) + " crossed) is " + (value ? "true" : "false") +
                (r.passed ? "" : std::string(", expected ") + (want ? "true" : "false"));
    return r;
  }

  auto within = [&](double x) {
    if (!std::isfinite(x)) return false;
    if (e.min && x < *e.min) return false;
    if (e.max && x > *e.max) return false;
    return true;
  };
  auto bounds = [&](double x) {
    if (!std::isfinite(x)) return std::string(" is undefined");
    if (e.min && x < *e.min) return " < min " + format(*e.min);
    if (e.max && x > *e.max) return " > max " + format(*e.max);
    std::string b;
    if (e.min) b += " >= " + format(*e.min);
    if (e.max) b += std::string(b.empty() ? "" : ",") + " <= " + format(*e.max);
    return b;
  };

  if (info->kind == MetricKind::scenario_number) {
    double x = kNaN;
    if (e.metric == "final_position_variance_m2") x = metrics.final_position_variance_m2;
    if (e.metric == "obstacle_crossed_fraction" && metrics.obstacle_crossed_fraction) {
      x = *metrics.obstacle_crossed_fraction;
    }
    r.value = x;
    r.passed = within(x);
    r.message = e.metric + " (over" + of_trials.substr(3) + ") = " + format(x) + bounds(x);
    return r;
  }

  std::vector<double> values;
  values.reserve(n);
  for (const auto& t : metrics.trials) values.push_back(trial_number(t, e.metric));
  if (e.of == Aggregate::each) {
    // The worst trial decides; report it.
    r.passed = n > 0;
    r.value = values.empty() ? kNaN : values.front();
    std::size_t worst = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!within(values[i])) {
        r.passed = false;
        r.value = values[i];
        worst = i;
        break;
      }
    }
    r.message =
        e.metric + " (each" + of_trials + ")" +
        (r.passed ? " within" + bounds(r.value)
                  : ": trial " + std::to_string(worst) + " = " + format(r.value) + bounds(r.value));
    return r;
  }
  const Spread s = spread(values);
  const double x = e.of == Aggregate::min ? s.min : e.of == Aggregate::max ? s.max : s.mean;
  r.value = x;
  r.passed = s.count == n && n > 0 && within(x);
  r.message =
      e.metric + " (" + std::string(to_string(e.of)) + of_trials + ") = " + format(x) + bounds(x);
  if (s.count != n) r.message += " (" + std::to_string(n - s.count) + " trials undefined)";
  return r;
}

}  // namespace wheg::engine
