#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include <wheg/engine/scenario_report.hpp>

namespace wheg::engine {
namespace {

nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

bool wanted(const Scenario& s, std::string_view metric) {
  for (const auto& m : s.metrics) {
    if (m == metric) return true;
  }
  return false;
}

nlohmann::json trial_json(const Scenario& s, const TrialResult& t) {
  nlohmann::json j = {{"index", t.index}, {"seed", t.seed}};
  for (const auto& info : metric_catalogue()) {
    if (!wanted(s, info.name)) continue;
    if (info.kind == MetricKind::per_trial_number) {
      j[std::string(info.name)] = number(trial_number(t.metrics, info.name));
    } else if (info.kind == MetricKind::per_trial_boolean) {
      j[std::string(info.name)] = t.metrics.obstacle_crossed
                                      ? nlohmann::json(*t.metrics.obstacle_crossed)
                                      : nlohmann::json(nullptr);
    }
  }
  j["simulated_s"] = t.simulated_s;
  j["csv"] = t.csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.csv.generic_string());
  j["error"] = t.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.error);
  j["stopped"] = t.stopped.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.stopped);
  return j;
}

nlohmann::json expectation_json(const ExpectationResult& r) {
  const Expectation& e = r.expectation;
  nlohmann::json j = {{"metric", e.metric}, {"of", std::string(to_string(e.of))}};
  if (e.min) j["min"] = *e.min;
  if (e.max) j["max"] = *e.max;
  if (e.equals) j["equals"] = *e.equals;
  j["value"] = number(r.value);
  j["passed"] = r.passed;
  j["message"] = r.message;
  if (!e.why.empty()) j["why"] = e.why;
  return j;
}

nlohmann::json scenario_json(const ScenarioResult& r) {
  const PreparedScenario& p = *r.prepared;
  const Scenario& s = p.scenario;
  nlohmann::json j = {{"name", s.name},
                      {"group", s.group},
                      {"file", s.file.generic_string()},
                      {"description", s.description},
                      {"controller", s.controller},
                      {"params", s.params},
                      {"robot", p.robot.name},
                      {"scene", p.scene.name},
                      {"fidelity", std::string(to_string(p.fidelity))},
                      {"duration_s", s.duration_s},
                      {"metrics_from_s", s.metrics_from_s},
                      {"trials_run", r.trials.size()},
                      {"seed", s.seed},
                      {"variance", std::string(to_string(s.variance))}};
  if (s.turn_window) {
    const TurnWindow& w = *s.turn_window;
    j["turn_window"] = {{"from_s", w.from_s},
                        {"to_s", w.to_s ? nlohmann::json(*w.to_s) : nlohmann::json(nullptr)},
                        {"chord_s", w.chord_s}};
  }
  if (s.climb) {
    const ClimbBlock& b = *s.climb;
    j["climb"] = {{"face_x_m", b.face_x_m},
                  {"top_z_m", b.top_z_m},
                  {"far_face_x_m", b.far_face_x_m},
                  {"start_nose_up_rad", b.start_nose_up_rad},
                  {"clearance_m", b.clearance_m},
                  {"hold_s", b.hold_s},
                  {"until_s", b.until_s ? nlohmann::json(*b.until_s) : nlohmann::json(nullptr)}};
  }
  nlohmann::json spreads = nlohmann::json::object();
  for (const auto& info : metric_catalogue()) {
    if (!wanted(s, info.name)) continue;
    const std::string key(info.name);
    switch (info.kind) {
      case MetricKind::per_trial_number: {
        std::vector<double> v;
        for (const auto& t : r.metrics.trials) v.push_back(trial_number(t, info.name));
        const Spread sp = spread(v);
        j[key] = number(sp.mean);
        spreads[key] = {{"mean", number(sp.mean)},
                        {"sd", number(sp.sd)},
                        {"min", number(sp.min)},
                        {"max", number(sp.max)},
                        {"count", sp.count}};
        break;
      }
      case MetricKind::per_trial_boolean: {
        // The scenario crossed when every trial did.
        bool all = !r.metrics.trials.empty();
        for (const auto& t : r.metrics.trials) all = all && t.obstacle_crossed.value_or(false);
        j[key] = all;
        break;
      }
      case MetricKind::scenario_number:
        if (info.name == "final_position_variance_m2") {
          j[key] = number(r.metrics.final_position_variance_m2);
        } else if (r.metrics.obstacle_crossed_fraction) {
          j[key] = number(*r.metrics.obstacle_crossed_fraction);
        }
        break;
    }
  }
  j["spread"] = spreads;
  nlohmann::json expectations = nlohmann::json::array();
  for (const auto& e : r.expectations) expectations.push_back(expectation_json(e));
  j["expectations"] = expectations;
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& t : r.trials) trials.push_back(trial_json(s, t));
  j["trials"] = trials;
  j["passed"] = r.passed;
  return j;
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids most control characters, even escaped.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' && c != '\r') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string seconds(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", x);
  return buf;
}

}  // namespace

std::string summary_json(const RunReport& report) {
  nlohmann::json scenarios = nlohmann::json::array();
  std::size_t failed = 0;
  for (const auto& s : report.scenarios) {
    scenarios.push_back(scenario_json(s));
    if (!s.passed) ++failed;
  }
  nlohmann::json j = {
      {"scenarios", scenarios},
      {"passed", report.passed},
      {"scenarios_failed", failed},
      {"run",
       {{"jobs", report.jobs},
        {"wall_s", report.wall_s},
        {"simulated_s", report.simulated_s},
        {"real_time_factor", report.wall_s > 0.0 ? report.simulated_s / report.wall_s : 0.0}}}};
  return j.dump(2) + "\n";
}

std::string junit_xml(const RunReport& report) {
  std::size_t failures = 0;
  for (const auto& s : report.scenarios) {
    if (!s.passed) ++failures;
  }
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out << "<testsuites name=\"wheg run\" tests=\"" << report.scenarios.size() << "\" failures=\""
      << failures << "\" errors=\"0\" time=\"" << seconds(report.wall_s) << "\">\n";
  // One suite per folder, in order of first appearance.
  std::vector<std::string> groups;
  for (const auto& s : report.scenarios) {
    const std::string& g = s.prepared->scenario.group;
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  for (const auto& g : groups) {
    std::size_t tests = 0;
    std::size_t failed = 0;
    double time = 0.0;
    for (const auto& s : report.scenarios) {
      if (s.prepared->scenario.group != g) continue;
      ++tests;
      if (!s.passed) ++failed;
      time += s.wall_s;
    }
    const std::string suite = g.empty() ? "scenarios" : g;
    out << "  <testsuite name=\"" << xml_escape(suite) << "\" tests=\"" << tests << "\" failures=\""
        << failed << "\" errors=\"0\" skipped=\"0\" time=\"" << seconds(time) << "\">\n";
    for (const auto& s : report.scenarios) {
      const Scenario& sc = s.prepared->scenario;
      if (sc.group != g) continue;
      out << "    <testcase classname=\"wheg." << xml_escape(suite) << "\" name=\""
          << xml_escape(sc.name) << "\" time=\"" << seconds(s.wall_s) << "\"";
      std::vector<std::string> broken;
      for (const auto& t : s.trials) {
        if (!t.error.empty()) broken.push_back("trial " + std::to_string(t.index) + ": " + t.error);
      }
      for (const auto& e : s.expectations) {
        if (!e.passed) broken.push_back(e.message);
      }
      if (s.passed) {
        out << "/>\n";
        continue;
      }
      std::string summary = broken.empty() ? "failed" : broken.front();
      if (broken.size() > 1) summary += " (and " + std::to_string(broken.size() - 1) + " more)";
      out << ">\n      <failure type=\"expectation\" message=\"" << xml_escape(summary) << "\">";
      for (const auto& b : broken) out << xml_escape(b) << "\n";
      out << "</failure>\n    </testcase>\n";
    }
    out << "  </testsuite>\n";
  }
  out << "</testsuites>\n";
  return out.str();
}

}  // namespace wheg::engine
