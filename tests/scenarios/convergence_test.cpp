// Convergence studies: the study file and its errors, the variant laid over a scene, the
// estimates with their standard errors, the fitted turn radius and the band.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <wheg/engine/convergence.hpp>

namespace wheg::engine {
namespace {

constexpr const char* kStudy = R"({
  "name": "s", "scenarios": ["a.json"], "trials": 3, "reference": "exact",
  "variants": [
    {"name": "exact", "fidelity": "articulated", "physics": {"axle": "hinge", "step_s": 0.00025}},
    {"name": "fast", "physics": {"axle": "bushing", "axle_tilt_stiffness_nm_rad": 900},
     "must_agree": true}
  ]})";

TEST(ConvergenceStudy, ParsesVariantsAsOverridesOfTheScenePhysics) {
  auto s = parse_study(kStudy);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  ASSERT_EQ(s->variants.size(), 2U);
  EXPECT_EQ(s->trials, 3);
  EXPECT_TRUE(s->variants[1].must_agree);
  EXPECT_FALSE(s->variants[1].fidelity.has_value());

  PreparedScenario p;
  p.fidelity = Fidelity::reduced;
  p.scene.physics.step_s = 0.002;
  p.scene.physics.erp = 0.5;
  const PreparedScenario exact = with_variant(p, s->variants[0]);
  EXPECT_EQ(exact.fidelity, Fidelity::articulated);
  EXPECT_EQ(exact.scene.physics.axle, AxleModel::hinge);
  EXPECT_DOUBLE_EQ(exact.scene.physics.step_s, 0.00025);
  EXPECT_DOUBLE_EQ(exact.scene.physics.erp, 0.5);  // the scene's own, kept
  const PreparedScenario fast = with_variant(p, s->variants[1]);
  EXPECT_EQ(fast.fidelity, Fidelity::reduced);  // the scenario's, kept
  EXPECT_DOUBLE_EQ(fast.scene.physics.step_s, 0.002);
  EXPECT_DOUBLE_EQ(fast.scene.physics.axle_tilt_stiffness_nm_rad, 900.0);
}

TEST(ConvergenceStudy, BadInputNamesThePathAndTheRange) {
  auto bad_step = parse_study(R"({"name": "s", "scenarios": ["a.json"], "reference": "x",
      "variants": [{"name": "x", "physics": {"step_s": 0.5}}]})");
  ASSERT_FALSE(bad_step.ok());
  EXPECT_EQ(bad_step.error().field, "variants[0].physics.step_s");
  EXPECT_NE(bad_step.error().message.find("0.02"), std::string::npos);

  auto unknown_key = parse_study(R"({"name": "s", "scenarios": ["a.json"], "reference": "x",
      "variants": [{"name": "x", "physics": {"stepsize": 0.001}}]})");
  ASSERT_FALSE(unknown_key.ok());
  EXPECT_NE(unknown_key.error().describe().find("stepsize"), std::string::npos);

  auto no_reference = parse_study(R"({"name": "s", "scenarios": ["a.json"], "reference": "y",
      "variants": [{"name": "x"}]})");
  ASSERT_FALSE(no_reference.ok());
  EXPECT_EQ(no_reference.error().field, "reference");
  EXPECT_NE(no_reference.error().message.find("x"), std::string::npos);

  auto twice = parse_study(R"({"name": "s", "scenarios": ["a.json"], "reference": "x",
      "variants": [{"name": "x"}, {"name": "x"}]})");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().field, "variants[1].name");

  auto no_scenarios = parse_study(R"({"name": "s", "scenarios": [], "reference": "x",
      "variants": [{"name": "x"}]})");
  ASSERT_FALSE(no_scenarios.ok());
  EXPECT_EQ(no_scenarios.error().field, "scenarios");

  auto trials = parse_study(R"({"name": "s", "scenarios": ["a"], "trials": 0, "reference": "x",
      "variants": [{"name": "x"}]})");
  ASSERT_FALSE(trials.ok());
  EXPECT_EQ(trials.error().field, "trials");
}

TEST(ConvergenceEstimate, FittedRadiusOfAnArc) {
  std::vector<TracePoint> arc;
  for (int i = 0; i <= 20; ++i) {
    const double a = 0.05 * i;  // one radian of a 0.8 m circle about (1, -2)
    arc.push_back({0.1 * i, 1.0 + 0.8 * std::cos(a), -2.0 + 0.8 * std::sin(a), 0.1});
  }
  EXPECT_NEAR(fitted_radius_m(arc), 0.8, 1e-9);
  std::vector<TracePoint> line;
  for (int i = 0; i < 10; ++i) line.push_back({0.1 * i, 0.1 * i, 0.2 * i, 0.1});
  EXPECT_TRUE(std::isnan(fitted_radius_m(line)));
  EXPECT_TRUE(std::isnan(fitted_radius_m({arc[0], arc[1]})));
}

ScenarioResult three_trials(PreparedScenario& p) {
  ScenarioResult r;
  r.prepared = &p;
  for (int i = 0; i < 3; ++i) {
    TrialResult t;
    t.index = i;
    t.metrics.samples = 100;
    t.metrics.height_mean_m = 0.10 + 0.01 * i;  // 0.10, 0.11, 0.12
    t.metrics.final_y_m = 0.1 * (i - 1);        // -0.1, 0, 0.1
    t.metrics.final_x_m = 3.0;
    t.metrics.yaw_change_rad = 0.01;
    t.metrics.obstacle_crossed = i != 1;
    r.trials.push_back(t);
  }
  TrialResult faulted;
  faulted.index = 3;
  faulted.metrics.height_mean_m = 5.0;
  faulted.error = "t = 1.2 s: wheel2.outer_hub blew up";
  r.trials.push_back(faulted);
  return r;
}

TEST(ConvergenceEstimate, MeanAndStandardErrorOverTheFinishedTrials) {
  PreparedScenario p;
  p.scenario.goal = CrossingGoal{1.0, std::nullopt};
  const ScenarioResult r = three_trials(p);
  const auto h = estimate(r, "height_mean_m");
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->trials, 3U);  // the faulted trial is left out
  EXPECT_NEAR(h->value, 0.11, 1e-12);
  EXPECT_NEAR(h->standard_error, 0.01 / std::sqrt(3.0), 1e-12);  // sample SD 0.01

  const auto var = estimate(r, "final_position_variance_m2");  // mean of y^2 about y = 0
  ASSERT_TRUE(var.has_value());
  EXPECT_NEAR(var->value, 0.02 / 3.0, 1e-12);

  const auto crossed = estimate(r, "obstacle_crossed_fraction");
  ASSERT_TRUE(crossed.has_value());
  EXPECT_EQ(crossed->count, 2U);
  EXPECT_NEAR(crossed->value, 2.0 / 3.0, 1e-12);

  // No turn in these trials: no radius; no goal: no crossing rate.
  EXPECT_FALSE(estimate(r, "turn_radius_m").has_value());
  PreparedScenario no_goal;
  ScenarioResult r2 = three_trials(no_goal);
  EXPECT_FALSE(estimate(r2, "obstacle_crossed_fraction").has_value());
}

TEST(ConvergenceCompare, TwoCombinedStandardErrorsOrOneTrialInN) {
  const Estimate ref{1.0, 0.03, 12, std::nullopt};
  EXPECT_TRUE(compare({1.09, 0.04, 12, std::nullopt}, ref).within);  // band 0.1
  const Comparison out = compare({1.11, 0.04, 12, std::nullopt}, ref);
  EXPECT_FALSE(out.within);
  EXPECT_NEAR(out.difference, 0.11, 1e-12);
  EXPECT_NEAR(out.band, 0.1, 1e-12);

  const Estimate crossed_ref{9.0 / 12, 0.1, 12, 9};
  EXPECT_TRUE(compare({10.0 / 12, 0.1, 12, 10}, crossed_ref).within);
  EXPECT_FALSE(compare({7.0 / 12, 0.1, 12, 7}, crossed_ref).within);
  // A single trial has no standard error: nothing can be shown to agree.
  EXPECT_FALSE(compare({1.0, NAN, 1, std::nullopt}, ref).within);
}

}  // namespace
}  // namespace wheg::engine
