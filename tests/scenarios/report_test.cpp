// summary.json and JUnit XML from a hand-made report (no physics): the JUnit document is
// well formed, has one testcase per scenario and lists the broken expectations.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <wheg/engine/scenario_report.hpp>
#include <wheg/engine/svg_report.hpp>

namespace wheg::engine {
namespace {

// A scenario that expects height_sd_m <= 0.01 (pass) or <= 0.001 (the trials give 0.003).
PreparedScenario prepared(std::string name, std::string group, bool pass = true) {
  PreparedScenario p;
  Expectation e;
  e.metric = "height_sd_m";
  e.max = pass ? 0.01 : 0.001;
  e.path = "expect.height_sd_m";
  p.scenario.expectations = {e};
  p.scenario.name = std::move(name);
  p.scenario.group = std::move(group);
  p.scenario.controller = "hopf";
  p.scenario.duration_s = 2.0;
  p.scenario.metrics = {"height_mean_m", "height_sd_m", "y_over_x", "final_position_variance_m2"};
  p.scenario.timeline = {TimelineEntry{}};
  p.scene.name = "flat";
  p.robot.name = "wheg5-paper";
  return p;
}

ScenarioResult result(const PreparedScenario& p) {
  ScenarioResult r;
  r.prepared = &p;
  for (int i = 0; i < 2; ++i) {
    TrialResult t;
    t.index = i;
    t.seed = trial_seed(1, i);
    t.metrics.height_mean_m = 0.1 + 0.01 * i;
    t.metrics.height_sd_m = 0.003;
    t.metrics.y_over_x = std::nan("");  // undefined: written as null
    for (int k = 0; k < 20; ++k) t.trace.push_back({0.1 * k, 0.01 * k, 0.001 * k * i, 0.1});
    r.trials.push_back(t);
  }
  finish_scenario(r);
  return r;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Report, SummaryHasEveryScenarioAndTrial) {
  const auto a = prepared("flat-straight-hopf", "paper");
  const auto b = prepared("a<b&\"c\"", "paper", false);
  RunReport report;
  report.scenarios = {result(a), result(b)};
  report.passed = false;
  const auto j = nlohmann::json::parse(summary_json(report));
  ASSERT_EQ(j["scenarios"].size(), 2U);
  const auto& s = j["scenarios"][0];
  EXPECT_EQ(s["name"], "flat-straight-hopf");
  EXPECT_EQ(s["controller"], "hopf");
  EXPECT_NEAR(s["height_mean_m"].get<double>(), 0.105, 1e-12);
  EXPECT_TRUE(s["y_over_x"].is_null());
  EXPECT_TRUE(s.contains("final_position_variance_m2"));
  EXPECT_FALSE(s.contains("speed_mean_m_s"));  // not asked for
  ASSERT_EQ(s["trials"].size(), 2U);
  EXPECT_NEAR(s["trials"][1]["height_mean_m"].get<double>(), 0.11, 1e-12);
  EXPECT_TRUE(s["trials"][1]["y_over_x"].is_null());
  EXPECT_EQ(s["passed"], true);
  EXPECT_EQ(j["scenarios"][1]["passed"], false);
  EXPECT_EQ(j["scenarios"][1]["expectations"][0]["passed"], false);
  EXPECT_EQ(j["scenarios_failed"], 1);
  EXPECT_EQ(j["passed"], false);
}

TEST(Report, JUnitIsWellFormedAndListsFailures) {
  const auto a = prepared("flat-straight-hopf", "paper");
  const auto b = prepared("a<b&\"c\"", "paper", false);
  const auto c = prepared("other", "tests");
  RunReport report;
  report.scenarios = {result(a), result(b), result(c)};
  const std::string x = junit_xml(report);
  EXPECT_EQ(x.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites", 0), 0U);
  EXPECT_NE(x.find("<testsuites name=\"wheg run\" tests=\"3\" failures=\"1\""), std::string::npos);
  EXPECT_EQ(count(x, "<testsuite "), 2U);
  EXPECT_EQ(count(x, "</testsuite>"), 2U);
  EXPECT_EQ(count(x, "<testcase "), 3U);
  EXPECT_EQ(count(x, "<failure "), 1U);
  EXPECT_NE(x.find("name=\"a&lt;b&amp;&quot;c&quot;\""), std::string::npos) << x;
  EXPECT_NE(x.find("message=\"height_sd_m (mean of 2 trials) = 0.003 &gt; max 0.001\""),
            std::string::npos)
      << x;
  // Every tag that opens closes, in order (a small well-formedness check).
  std::vector<std::string> stack;
  for (std::size_t i = x.find('<', 1); i != std::string::npos; i = x.find('<', i + 1)) {
    const std::size_t end = x.find('>', i);
    ASSERT_NE(end, std::string::npos);
    const std::string tag = x.substr(i + 1, end - i - 1);
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty()) << tag;
      EXPECT_EQ(stack.back(), tag.substr(1));
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find(' ')));
    }
    EXPECT_EQ(tag.find('<'), std::string::npos) << "unescaped < in " << tag;
  }
  EXPECT_TRUE(stack.empty());
}

TEST(Report, SvgDrawsEveryTrial) {
  const auto a = prepared("flat-straight-hopf", "paper");
  const auto r = result(a);
  const std::string svg = svg_report(r);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0U);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // Per trial a path and a height line, plus the two means.
  EXPECT_EQ(count(svg, "<polyline"), 2U * r.trials.size() + 2U);
}

}  // namespace
}  // namespace wheg::engine
