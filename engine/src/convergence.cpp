// Convergence studies: the study file, the variant applied to a scenario, the estimates of
// the paper's metrics with their standard errors, and the comparison with the reference.

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include <wheg/engine/convergence.hpp>
#include <wheg/robot/json_document.hpp>
#include <wheg/robot/json_reader.hpp>

namespace wheg::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A trial counts as a turn, and gets a fitted radius, when its heading changed this much.
constexpr double kTurnMinYawRad = 0.5;

ModelVariant read_variant(JsonReader r) {
  ModelVariant v;
  v.name = r.string("name");
  v.summary = r.string_or("summary", "");
  if (r.has("fidelity")) {
    v.fidelity = parse_fidelity(r.choice("fidelity", {"articulated", "reduced"}));
  } else {
    r.boolean_or("fidelity", false);  // listed as known in an unknown-key error
  }
  if (r.has("physics")) {
    JsonReader p = r.object("physics");
    v.physics = read_physics_override(p);
    p.reject_unknown_keys();
  }
  v.must_agree = r.boolean_or("must_agree", false);
  r.reject_unknown_keys();
  return v;
}

// Sample mean and standard error of the finite values.
Estimate mean_estimate(const std::vector<double>& values) {
  Estimate e;
  double sum = 0.0;
  for (double x : values) {
    if (!std::isfinite(x)) continue;
    sum += x;
    ++e.trials;
  }
  if (e.trials == 0) return {kNaN, kNaN, 0, std::nullopt};
  const auto n = static_cast<double>(e.trials);
  e.value = sum / n;
  double squares = 0.0;
  for (double x : values) {
    if (std::isfinite(x)) squares += (x - e.value) * (x - e.value);
  }
  e.standard_error = e.trials > 1 ? std::sqrt(squares / (n - 1.0) / n) : kNaN;
  return e;
}

// Trials that ran to the end and have samples in the metrics window.
std::vector<const TrialResult*> finished_trials(const ScenarioResult& result) {
  std::vector<const TrialResult*> ok;
  for (const auto& t : result.trials) {
    if (t.error.empty() && t.metrics.samples > 0) ok.push_back(&t);
  }
  return ok;
}

// Each trial's share of the final-position variance (docs/scenarios.md): the squared drift
// from y = 0, or the squared distance from the trials' mean end point (n/(n-1) so that the
// mean of the shares is the unbiased variance).
std::vector<double> variance_shares(const std::vector<const TrialResult*>& trials,
                                    VarianceReference reference) {
  std::vector<double> shares;
  if (reference == VarianceReference::about_y0) {
    for (const auto* t : trials) shares.push_back(t->metrics.final_y_m * t->metrics.final_y_m);
    return shares;
  }
  if (trials.size() < 2) return shares;
  double mx = 0.0;
  double my = 0.0;
  for (const auto* t : trials) {
    mx += t->metrics.final_x_m;
    my += t->metrics.final_y_m;
  }
  const auto n = static_cast<double>(trials.size());
  mx /= n;
  my /= n;
  for (const auto* t : trials) {
    const double dx = t->metrics.final_x_m - mx;
    const double dy = t->metrics.final_y_m - my;
    shares.push_back((dx * dx + dy * dy) * n / (n - 1.0));
  }
  return shares;
}

double turn_radius_m(const TrialResult& trial, double from_s) {
  if (std::fabs(trial.metrics.yaw_change_rad) < kTurnMinYawRad) return kNaN;
  std::vector<TracePoint> window;
  for (const auto& p : trial.trace) {
    if (p.t_s >= from_s) window.push_back(p);
  }
  return fitted_radius_m(window);
}

}  // namespace

Expected<ConvergenceStudy> parse_study(std::string_view json_text) {
  auto doc = parse_json_document(json_text);
  if (!doc) return doc.error();
  JsonReader root(*doc, "");
  ConvergenceStudy s;
  s.name = root.string("name");
  s.summary = root.string_or("summary", "");
  s.scenarios = root.strings_or("scenarios");
  if (root.ok() && s.scenarios.empty()) root.fail("scenarios", "must list at least one scenario");
  s.trials = root.integer_or("trials", s.trials, 1, 1000);
  if (root.has("duration_s")) {
    s.duration_s = root.number("duration_s", Range::closed(1.0, 3600.0));
  } else {
    root.boolean_or("duration_s", false);
  }
  s.reference = root.string("reference");
  for (auto& v : root.objects("variants", 1, 64)) s.variants.push_back(read_variant(std::move(v)));
  root.reject_unknown_keys();
  if (auto st = root.status(); !st) return st.error();

  std::set<std::string> names;
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    if (!names.insert(s.variants[i].name).second) {
      return Error{"the name \"" + s.variants[i].name + "\" is taken by an earlier variant",
                   "variants[" + std::to_string(i) + "].name"};
    }
  }
  if (!names.contains(s.reference)) {
    std::string known;
    for (const auto& v : s.variants) known += (known.empty() ? "" : ", ") + v.name;
    return Error{"must name one of the variants (" + known + ")", "reference"};
  }
  return s;
}

Expected<ConvergenceStudy> load_study(const std::filesystem::path& file) {
  auto text = read_text_file(file, "study file");
  if (!text) return text.error();
  auto s = parse_study(*text);
  if (!s) return Error{s.error().message, file.filename().string() + ": " + s.error().field};
  s.value().source = file;
  return s;
}

Expected<std::filesystem::path> resolve_study(const std::filesystem::path& asset_dir,
                                              const std::string& spec) {
  std::error_code ec;
  if (spec.empty()) return Error{"is empty: give a study name or a file", "STUDY"};
  if (std::filesystem::is_regular_file(spec, ec)) return std::filesystem::path(spec);
  if (spec.find('/') == std::string::npos && spec.find(".json") == std::string::npos) {
    auto candidate = asset_dir / "studies" / (spec + ".json");
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  return Error{"no such file, and no study of that name in " + (asset_dir / "studies").string(),
               spec};
}

PreparedScenario with_variant(PreparedScenario prepared, const ModelVariant& variant) {
  if (variant.fidelity) prepared.fidelity = *variant.fidelity;
  prepared.scene.physics = variant.physics.applied_to(prepared.scene.physics);
  return prepared;
}

const std::vector<StudyMetric>& study_metrics() {
  static const std::vector<StudyMetric> metrics = {
      {"height_mean_m", "m", "wheel-centre plane above the ground (Table III)"},
      {"height_sd_m", "m", "its standard deviation within a trial (Table III)"},
      {"speed_mean_m_s", "m/s", "distance along the start heading / time"},
      {"path_speed_m_s", "m/s", "horizontal path length / time"},
      {"yaw_change_rad", "rad", "heading at the end of the trial"},
      {"final_y_m", "m", "drift to the left at the end, start frame (Table III Y/X)"},
      {"final_position_variance_m2", "m^2", "spread of the end points (Table IV)"},
      {"turn_radius_m", "m", "circle fitted to the path over the metrics window (turns)"},
      {"obstacle_crossed_fraction", "1", "trials that crossed the obstacle (Table VI)"},
  };
  return metrics;
}

std::optional<Estimate> estimate(const ScenarioResult& result, std::string_view metric) {
  const auto trials = finished_trials(result);
  const Scenario* scenario = result.prepared ? &result.prepared->scenario : nullptr;
  if (metric == "obstacle_crossed_fraction") {
    if (!scenario || !scenario->goal) return std::nullopt;
    Estimate e;
    e.trials = trials.size();
    e.count = 0;
    for (const auto* t : trials) *e.count += t->metrics.obstacle_crossed.value_or(false) ? 1 : 0;
    if (e.trials == 0) return Estimate{kNaN, kNaN, 0, 0};
    const auto n = static_cast<double>(e.trials);
    e.value = static_cast<double>(*e.count) / n;
    e.standard_error = std::sqrt(e.value * (1.0 - e.value) / n);
    return e;
  }
  std::vector<double> values;
  if (metric == "final_position_variance_m2") {
    if (!scenario) return std::nullopt;
    values = variance_shares(trials, scenario->variance);
  } else if (metric == "turn_radius_m") {
    const double from_s = scenario ? scenario->metrics_from_s : 0.0;
    for (const auto* t : trials) values.push_back(turn_radius_m(*t, from_s));
    if (std::none_of(values.begin(), values.end(), [](double x) { return std::isfinite(x); })) {
      return std::nullopt;
    }
  } else {
    for (const auto* t : trials) values.push_back(trial_number(t->metrics, metric));
  }
  return mean_estimate(values);
}

double fitted_radius_m(const std::vector<TracePoint>& points) {
  if (points.size() < 3) return kNaN;
  // x^2 + y^2 + D x + E y + F = 0 in least squares, about the centroid for conditioning.
  double cx = 0.0;
  double cy = 0.0;
  for (const auto& p : points) {
    cx += p.x_m;
    cy += p.y_m;
  }
  cx /= static_cast<double>(points.size());
  cy /= static_cast<double>(points.size());
  double a[3][4] = {};
  for (const auto& p : points) {
    const double x = p.x_m - cx;
    const double y = p.y_m - cy;
    const double row[3] = {x, y, 1.0};
    const double rhs = -(x * x + y * y);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a[i][j] += row[i] * row[j];
      a[i][3] += row[i] * rhs;
    }
  }
  // Gaussian elimination with partial pivoting on the 3x3 normal equations.
  for (int c = 0; c < 3; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 3; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[pivot][c])) pivot = r;
    }
    if (std::fabs(a[pivot][c]) < 1e-12) return kNaN;
    for (int j = 0; j < 4; ++j) std::swap(a[c][j], a[pivot][j]);
    for (int r = 0; r < 3; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (int j = c; j < 4; ++j) a[r][j] -= f * a[c][j];
    }
  }
  const double d = a[0][3] / a[0][0];
  const double e = a[1][3] / a[1][1];
  const double f = a[2][3] / a[2][2];
  const double r2 = 0.25 * (d * d + e * e) - f;
  return r2 > 0.0 ? std::sqrt(r2) : kNaN;
}

Comparison compare(const Estimate& variant, const Estimate& reference) {
  Comparison c;
  c.difference = variant.value - reference.value;
  if (variant.count && reference.count && variant.trials > 0 && reference.trials > 0) {
    // One trial in n, on the rate.
    c.band = 1.0 / static_cast<double>(std::max(variant.trials, reference.trials)) + 1e-12;
  } else {
    c.band = 2.0 * std::hypot(variant.standard_error, reference.standard_error);
  }
  c.within =
      std::isfinite(c.difference) && std::isfinite(c.band) && std::fabs(c.difference) <= c.band;
  return c;
}

}  // namespace wheg::engine
