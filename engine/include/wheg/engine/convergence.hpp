#pragma once
// A convergence study (docs/validation.md): the same scenarios, with the same trial seeds,
// run under several model variants (axle, physics step, bushing settings, fidelity), and
// every metric the paper reports compared with its standard error over the trials against
// one reference variant (the exact hinge at the smallest step). Pure functions of the run
// results: running the trials is scenario_runner's job, printing is app/'s.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/engine/fidelity.hpp>
#include <wheg/engine/physics_override.hpp>
#include <wheg/engine/scenario.hpp>
#include <wheg/engine/scenario_runner.hpp>

namespace wheg::engine {

struct ModelVariant {
  std::string name;
  std::string summary;
  std::optional<Fidelity> fidelity;  // unset: the scenario's
  PhysicsOverride physics;           // laid over each scene's own physics
  // The variant is claimed to agree with the reference: `wheg converge --check` fails when
  // one of its metrics lies outside the band.
  bool must_agree = false;
  bool operator==(const ModelVariant&) const = default;
};

struct ConvergenceStudy {
  std::string name;
  std::string summary;
  std::vector<std::string> scenarios;  // scenario files, relative to the study's folder
  int trials = 12;
  std::optional<double> duration_s;  // overrides every scenario's (shorter studies)
  std::string reference;             // the name of one of the variants
  std::vector<ModelVariant> variants;
  std::filesystem::path source;  // the file it was read from
  bool operator==(const ConvergenceStudy&) const = default;
};

// Errors name the JSON path and the allowed range, as for scenes.
Expected<ConvergenceStudy> parse_study(std::string_view json_text);
Expected<ConvergenceStudy> load_study(const std::filesystem::path& file);

// A study file: a name in <asset_dir>/studies/ or a path.
Expected<std::filesystem::path> resolve_study(const std::filesystem::path& asset_dir,
                                              const std::string& spec);

// The scenario as the variant runs it: its fidelity and the override over the scene physics.
PreparedScenario with_variant(PreparedScenario prepared, const ModelVariant& variant);

// A mean over trials with its standard error (sample SD / sqrt(n)); a rate is a count of
// trials over n with the binomial standard error. NaN when no trial defines the value.
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;
  std::size_t trials = 0;
  std::optional<std::size_t> count;  // rates: the trials where it happened
};

// The metrics of the paper a study compares, in report order.
struct StudyMetric {
  std::string_view name;
  std::string_view unit;
  std::string_view description;
};
const std::vector<StudyMetric>& study_metrics();

// The estimate of one study metric over a scenario's finished trials (trials that faulted
// are left out); nullopt when the metric does not apply to the scenario (no goal, no turn).
std::optional<Estimate> estimate(const ScenarioResult& result, std::string_view metric);

// Radius of the circle that best fits the points (algebraic least squares); NaN for fewer
// than three points or points on a line.
double fitted_radius_m(const std::vector<TracePoint>& points);

// A variant's estimate against the reference's. The band is two combined standard errors
// for a mean; for a rate, one trial in n.
struct Comparison {
  double difference = 0.0;  // variant - reference
  double band = 0.0;        // the largest |difference| that counts as agreement
  bool within = false;
};
Comparison compare(const Estimate& variant, const Estimate& reference);

}  // namespace wheg::engine
