// Tiny scenarios end to end through the runner: the numbers do not depend on the number of
// workers, the CSVs have the recorder's columns and one row a tick, and expectations decide
// the outcome.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <wheg/controllers/host.hpp>
#include <wheg/core/recorder.hpp>
#include <wheg/engine/scenario_report.hpp>
#include <wheg/engine/scenario_runner.hpp>

namespace wheg::engine {
namespace {

const std::filesystem::path kAssets(WHEG_ASSET_DIR);
const std::filesystem::path kData(WHEG_SCENARIO_DATA);

const controllers::Registry& registry() {
  static const controllers::Registry r = controllers::Registry::scan({WHEG_PLUGIN_DIR});
  return r;
}

ControllerFactory factory() {
  return [](const std::string& name, const ControllerParams& params,
            const RobotDescription& robot) { return registry().create(name, robot, params); };
}

std::vector<PreparedScenario> load(const std::vector<std::string>& names) {
  std::vector<PreparedScenario> out;
  PrepareOptions options;
  options.asset_dir = kAssets;
  for (const auto& n : names) {
    auto s = load_scenario(kData / (n + ".json"));
    EXPECT_TRUE(s.ok()) << s.error().describe();
    auto p = prepare_scenario(*s, options, factory());
    EXPECT_TRUE(p.ok()) << p.error().describe();
    out.push_back(std::move(p).value());
  }
  return out;
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Per process: ctest runs each test case as its own process, several at once, and every one
// of them runs the suite set-up.
std::filesystem::path fresh(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("wheg_runner_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

class Runner : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenarios_ = new std::vector<PreparedScenario>(load({"tiny-pass", "tiny-fail"}));
    for (int jobs : {1, 2}) {
      RunOptions o;
      o.jobs = jobs;
      o.out_dir = fresh("jobs" + std::to_string(jobs));
      reports_[jobs - 1] = new RunReport(run_scenarios(*scenarios_, o, factory()));
      dirs_[jobs - 1] = o.out_dir;
    }
  }
  static void TearDownTestSuite() {
    for (auto*& r : reports_) {
      delete r;
      r = nullptr;
    }
    for (const auto& d : dirs_) std::filesystem::remove_all(d);
    delete scenarios_;
    scenarios_ = nullptr;
  }
  static std::vector<PreparedScenario>* scenarios_;
  static RunReport* reports_[2];
  static std::filesystem::path dirs_[2];
};
std::vector<PreparedScenario>* Runner::scenarios_ = nullptr;
RunReport* Runner::reports_[2] = {nullptr, nullptr};
std::filesystem::path Runner::dirs_[2];

TEST_F(Runner, ResultsDoNotDependOnTheNumberOfWorkers) {
  const auto one = nlohmann::json::parse(summary_json(*reports_[0]));
  const auto two = nlohmann::json::parse(summary_json(*reports_[1]));
  EXPECT_EQ(one["run"]["jobs"], 1);
  EXPECT_EQ(two["run"]["jobs"], 2);
  // Every number, bit for bit (nlohmann prints doubles round-trip).
  EXPECT_EQ(one["scenarios"].dump(), two["scenarios"].dump());
  for (const char* csv :
       {"tiny-pass/trial-00.csv", "tiny-pass/trial-01.csv", "tiny-fail/trial-00.csv"}) {
    const std::string a = read(dirs_[0] / csv);
    EXPECT_FALSE(a.empty()) << csv;
    EXPECT_EQ(a, read(dirs_[1] / csv)) << csv;
  }
}

TEST_F(Runner, TrialsDifferBySeedAndRepeat) {
  const auto& trials = reports_[0]->scenarios[0].trials;
  ASSERT_EQ(trials.size(), 2U);
  EXPECT_NE(trials[0].seed, trials[1].seed);
  // Random initial phases: the two Kuramoto trials do not move alike.
  EXPECT_NE(trials[0].metrics.final_y_m, trials[1].metrics.final_y_m);
  // A single trial run alone is the same trial as inside the batch.
  const TrialResult again = run_trial((*scenarios_)[0], 1, RunOptions{}, factory(), nullptr);
  EXPECT_EQ(again.metrics.final_x_m, trials[1].metrics.final_x_m);
  EXPECT_EQ(again.metrics.height_sd_m, trials[1].metrics.height_sd_m);
}

TEST_F(Runner, ExpectationsDecideTheOutcome) {
  const RunReport& r = *reports_[0];
  ASSERT_EQ(r.scenarios.size(), 2U);
  EXPECT_TRUE(r.scenarios[0].passed);
  for (const auto& t : r.scenarios[0].trials) EXPECT_TRUE(t.error.empty()) << t.error;
  EXPECT_FALSE(r.scenarios[1].passed);
  ASSERT_EQ(r.scenarios[1].expectations.size(), 1U);
  EXPECT_FALSE(r.scenarios[1].expectations[0].passed);
  EXPECT_FALSE(r.passed);
  // The robot drove: a sane height and forward motion.
  const auto& m = r.scenarios[0].trials[0].metrics;
  EXPECT_GT(m.height_mean_m, 0.08);
  EXPECT_LT(m.height_mean_m, 0.13);
  EXPECT_GT(m.final_x_m, 0.05);
}

TEST_F(Runner, CsvHasTheRecorderColumnsAndOneRowATick) {
  std::ifstream in(dirs_[0] / "tiny-pass" / "trial-00.csv");
  std::string header;
  std::getline(in, header);
  auto ctl = registry().create("kuramoto", (*scenarios_)[0].robot, {});
  ASSERT_TRUE(ctl.ok());
  std::vector<std::string> names((*ctl)->state_names().begin(), (*ctl)->state_names().end());
  std::string expected;
  for (const auto& c : Recorder::columns(names)) expected += (expected.empty() ? "" : ",") + c;
  EXPECT_EQ(header, expected);
  std::size_t rows = 0;
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 75U);  // 1.5 s at 50 Hz
  // The last row is the state read at the start of the last tick.
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), 1.48, 1e-9);
  EXPECT_EQ(reports_[0]->scenarios[0].trials[0].csv,
            std::filesystem::path("tiny-pass/trial-00.csv"));
}

}  // namespace
}  // namespace wheg::engine

namespace wheg::engine {
namespace {

TEST(RunnerEdge, DrivingOffTheTerrainEndsTheTrialWithoutAFault) {
  const auto scenarios = load({"off-the-edge"});  // its scene is a path relative to the file
  ASSERT_EQ(scenarios.size(), 1U);
  EXPECT_EQ(scenarios[0].scene.name, "tiny-terrain");
  const RunReport r = run_scenarios(scenarios, RunOptions{}, factory());
  const TrialResult& t = r.scenarios[0].trials[0];
  EXPECT_TRUE(t.error.empty()) << t.error;
  EXPECT_NE(t.stopped.find("terrain's edge"), std::string::npos) << t.stopped;
  EXPECT_LT(t.simulated_s, 3.9);
  EXPECT_GT(t.metrics.final_x_m, 0.3);
  EXPECT_TRUE(r.scenarios[0].passed);
  const auto j = nlohmann::json::parse(summary_json(r));
  EXPECT_TRUE(j["scenarios"][0]["trials"][0]["stopped"].is_string());
}

TEST(RunnerMeshes, TrialsWithTriangleMeshesRunSafelyAndRepeat) {
  // Mesh trials next to each other and next to a plain one; the same bits for 1 and 2 workers.
  const auto scenarios = load({"tiny-rocks", "tiny-pass"});
  std::string dumps[2];
  for (int jobs : {1, 2}) {
    RunOptions o;
    o.jobs = jobs;
    const RunReport r = run_scenarios(scenarios, o, factory());
    for (const auto& s : r.scenarios) {
      for (const auto& t : s.trials) EXPECT_TRUE(t.error.empty()) << t.error;
    }
    EXPECT_GT(r.scenarios[0].trials[0].metrics.final_x_m, 0.2);
    dumps[jobs - 1] = nlohmann::json::parse(summary_json(r))["scenarios"].dump();
  }
  EXPECT_EQ(dumps[0], dumps[1]);
}

}  // namespace
}  // namespace wheg::engine
