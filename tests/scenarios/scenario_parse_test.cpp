// Scenario files: what a good one gives, and every class of bad input refused with the JSON
// path (parse_scenario for the document itself, prepare_scenario for what needs the robot,
// the scene and the controller).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <wheg/controllers/host.hpp>
#include <wheg/engine/scenario.hpp>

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

// A valid document with one key replaced (or added, or removed with a null value).
std::string doc_with(const std::string& key, const std::string& value_json) {
  std::string base = R"({
    "description": "d",
    "scene": "flat",
    "controller": "hopf",
    "timeline": [{"t_s": 0, "v_m_s": 0.1, "h_m": 0.1, "mode": "legged"}, {"t_s": 1, "w_rad_s": 0.1}],
    "duration_s": 2)";
  if (!key.empty()) base += ", \"" + key + "\": " + value_json;
  return base + "}";
}

Error parse_error(const std::string& text) {
  auto s = parse_scenario(text, "t");
  EXPECT_FALSE(s.ok()) << "accepted: " << text;
  return s.ok() ? Error{} : s.error();
}

TEST(ScenarioParse, ReadsEveryField) {
  const auto s = parse_scenario(R"({
    "description": "all of it",
    "notes": ["a", "b"],
    "robot": "wheg5-repo",
    "scene": "uniform-2",
    "fidelity": "reduced",
    "controller": {"name": "kuramoto", "params": {"k_omega": 4, "coupling_k": 2}},
    "start": {"position_m": [0, -1], "yaw_rad": 0.5, "height_m": 0.1, "random_outer_hub": true},
    "timeline": [
      {"t_s": 0, "v_m_s": 0, "w_rad_s": 0, "h_m": 0.1, "mode": "rolling"},
      {"t_s": 0.5, "v_m_s": 0.15},
      {"t_s": 3, "mode": "legged", "h_m": 0.09}
    ],
    "duration_s": 20, "metrics_from_s": 5, "trials": 12, "seed": 42,
    "metrics": ["height_sd_m"],
    "goal": {"x_m": 1.5, "y_max_m": 0.5},
    "expect": {"height_sd_m": {"max": 0.01, "of": "each", "why": "paper"},
               "obstacle_crossed": {"equals": true},
               "final_position_variance_m2": {"min": 0, "max": 0.05}}
  })",
                                "full");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_EQ(s->name, "full");
  EXPECT_EQ(s->robot_spec, "wheg5-repo");
  EXPECT_EQ(s->scene_spec, "uniform-2");
  EXPECT_EQ(s->fidelity, Fidelity::reduced);
  EXPECT_EQ(s->controller, "kuramoto");
  EXPECT_EQ(s->params.at("k_omega"), 4.0);
  EXPECT_EQ(s->params.at("coupling_k"), 2.0);
  ASSERT_TRUE(s->start.position_m);
  EXPECT_EQ((*s->start.position_m)[1], -1.0);
  EXPECT_EQ(s->start.yaw_rad, 0.5);
  EXPECT_EQ(s->start.height_m, 0.1);
  EXPECT_TRUE(s->start.random_outer_hub);
  ASSERT_EQ(s->timeline.size(), 3U);
  // Entries inherit what they leave out.
  EXPECT_EQ(s->timeline[1].command.mode, WheelMode::rolling);
  EXPECT_EQ(s->timeline[1].command.v_m_s, 0.15);
  EXPECT_EQ(s->timeline[2].command.v_m_s, 0.15);
  EXPECT_EQ(s->timeline[2].command.h_m, 0.09);
  EXPECT_EQ(s->timeline[2].command.mode, WheelMode::legged);
  EXPECT_EQ(s->trials, 12);
  EXPECT_EQ(s->seed, 42U);
  EXPECT_EQ(s->metrics_from_s, 5.0);
  ASSERT_TRUE(s->goal);
  EXPECT_EQ(s->goal->y_max_m, 0.5);
  // The listed metric plus those the expectations need, in catalogue order.
  EXPECT_EQ(s->metrics, (std::vector<std::string>{"height_sd_m", "obstacle_crossed",
                                                  "final_position_variance_m2"}));
  ASSERT_EQ(s->expectations.size(), 3U);
  const auto& e = s->expectations[1];  // the catalogue order of nlohmann's sorted keys
  EXPECT_EQ(e.metric, "height_sd_m");
  EXPECT_EQ(e.of, Aggregate::each);
  EXPECT_EQ(e.max, 0.01);
  EXPECT_EQ(e.why, "paper");
  EXPECT_EQ(e.path, "expect.height_sd_m");
}

TEST(ScenarioParse, DefaultsFollowTheTimeline) {
  const auto straight = parse_scenario(
      R"({"scene": "flat", "controller": "hopf", "duration_s": 4,
          "timeline": [{"t_s": 0, "v_m_s": 0.1}]})",
      "s");
  ASSERT_TRUE(straight.ok()) << straight.error().describe();
  EXPECT_EQ(straight->variance, VarianceReference::about_y0);
  EXPECT_EQ(straight->trials, 1);
  EXPECT_EQ(straight->metrics_from_s, 1.0);
  EXPECT_EQ(straight->timeline[0].command.h_m, DriveCommand{}.h_m);
  // No goal: no crossing metric.
  for (const auto& m : straight->metrics) EXPECT_NE(m, "obstacle_crossed");
  const auto turn = parse_scenario(doc_with("", ""), "t");
  ASSERT_TRUE(turn.ok()) << turn.error().describe();
  EXPECT_EQ(turn->variance, VarianceReference::about_mean);
}

TEST(ScenarioParse, CommandAtFollowsTheSteps) {
  const auto s = parse_scenario(doc_with("", ""), "t");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(command_at(*s, 0.0).w_rad_s, 0.0);
  EXPECT_EQ(command_at(*s, 0.98).w_rad_s, 0.0);
  EXPECT_EQ(command_at(*s, 1.0).w_rad_s, 0.1);
  EXPECT_EQ(command_at(*s, 1.5).v_m_s, 0.1);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string field;        // the JSON path the error must name
  std::string message_has;  // and a piece of its message
};

class ScenarioBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioBadInput, IsRefusedWithItsPath) {
  const Error e = parse_error(GetParam().text);
  EXPECT_EQ(e.field, GetParam().field) << e.describe();
  EXPECT_NE(e.message.find(GetParam().message_has), std::string::npos) << e.describe();
}

const std::string kTimeline = R"("timeline": [{"t_s": 0, "v_m_s": 0.1}])";

INSTANTIATE_TEST_SUITE_P(
    Scenario, ScenarioBadInput,
    ::testing::Values(
        BadCase{"not_json", "{\"scene\": ", "(document)", "not valid JSON"},
        BadCase{"not_an_object", "[1, 2]", "(document)", "must be an object"},
        BadCase{"unknown_root_key", doc_with("colour", "\"red\""), "colour", "unknown key"},
        BadCase{"missing_scene", R"({"controller": "hopf", "duration_s": 1, )" + kTimeline + "}",
                "scene", "is required"},
        BadCase{"missing_controller", R"({"scene": "flat", "duration_s": 1, )" + kTimeline + "}",
                "controller", "is required"},
        BadCase{"controller_wrong_type", doc_with("controller", "3"), "controller",
                "controller name or an object"},
        BadCase{"controller_unknown_key", doc_with("controller", R"({"name": "hopf", "gain": 1})"),
                "controller.gain", "unknown key"},
        BadCase{"param_not_number",
                doc_with("controller", R"({"name": "hopf", "params": {"a": "fast"}})"),
                "controller.params.a", "must be a number"},
        BadCase{"params_not_object", doc_with("controller", R"({"name": "hopf", "params": [1]})"),
                "controller.params", "must be an object"},
        BadCase{"duration_wrong_type",
                R"({"scene": "flat", "controller": "hopf", "duration_s": "10", )" + kTimeline + "}",
                "duration_s", "must be a number"},
        BadCase{"duration_zero",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 0, )" + kTimeline + "}",
                "duration_s", "must be in (0, 3600]"},
        BadCase{"trials_zero", doc_with("trials", "0"), "trials", "[1, 1000]"},
        BadCase{"trials_fraction", doc_with("trials", "2.5"), "trials", "must be an integer"},
        BadCase{"seed_negative", doc_with("seed", "-1"), "seed", "must be an integer"},
        BadCase{"fidelity_unknown", doc_with("fidelity", "\"exact\""), "fidelity",
                "articulated, reduced"},
        BadCase{"metrics_from_after_end", doc_with("metrics_from_s", "5"), "metrics_from_s",
                "less than duration_s"},
        BadCase{"timeline_empty",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 1, "timeline": []})",
                "timeline", "entries"},
        BadCase{"timeline_not_at_zero",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 1,
                    "timeline": [{"t_s": 0.5}]})",
                "timeline[0].t_s", "t_s = 0"},
        BadCase{"timeline_not_increasing",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 3,
                    "timeline": [{"t_s": 0}, {"t_s": 1}, {"t_s": 1}]})",
                "timeline[2].t_s", "later than"},
        BadCase{"timeline_after_end",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 1,
                    "timeline": [{"t_s": 0}, {"t_s": 1}]})",
                "timeline[1].t_s", "before duration_s"},
        BadCase{"timeline_unknown_key",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 2,
                    "timeline": [{"t_s": 0}, {"t_s": 1, "speed": 2}]})",
                "timeline[1].speed", "unknown key"},
        BadCase{"timeline_bad_mode",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 2,
                    "timeline": [{"t_s": 0, "mode": "walking"}]})",
                "timeline[0].mode", "rolling, legged"},
        BadCase{"timeline_wrong_type",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 2,
                    "timeline": [{"t_s": 0, "v_m_s": "fast"}]})",
                "timeline[0].v_m_s", "must be a number"},
        BadCase{"timeline_speed_out_of_range",
                R"({"scene": "flat", "controller": "hopf", "duration_s": 2,
                    "timeline": [{"t_s": 0, "v_m_s": 9}]})",
                "timeline[0].v_m_s", "[-2, 2]"},
        BadCase{"start_unknown_key", doc_with("start", R"({"x_m": 1})"), "start.x_m",
                "unknown key"},
        BadCase{"start_collapsed_and_height",
                doc_with("start", R"({"collapsed": true, "height_m": 0.1})"), "start.collapsed",
                "height_m"},
        BadCase{"start_position_short", doc_with("start", R"({"position_m": [1]})"),
                "start.position_m", "array of 2 numbers"},
        BadCase{"unknown_metric", doc_with("metrics", R"(["height_cm"])"), "metrics[0]",
                "unknown metric"},
        BadCase{"expect_unknown_metric", doc_with("expect", R"({"height_cm": {"max": 1}})"),
                "expect.height_cm", "unknown metric"},
        BadCase{"expect_not_object", doc_with("expect", R"({"height_sd_m": 0.01})"),
                "expect.height_sd_m", "must be an object"},
        BadCase{"expect_no_bound", doc_with("expect", R"({"height_sd_m": {"of": "mean"}})"),
                "expect.height_sd_m.max", "give min, max or both"},
        BadCase{"expect_unknown_key", doc_with("expect", R"({"height_sd_m": {"maximum": 1}})"),
                "expect.height_sd_m.maximum", "unknown key"},
        BadCase{"expect_min_above_max",
                doc_with("expect", R"({"height_sd_m": {"min": 0.2, "max": 0.1}})"),
                "expect.height_sd_m.min", "must not exceed max"},
        BadCase{"expect_bad_aggregate",
                doc_with("expect", R"({"height_sd_m": {"max": 0.1, "of": "median"}})"),
                "expect.height_sd_m.of", "mean, min, max, each"},
        BadCase{"expect_bound_wrong_type", doc_with("expect", R"({"height_sd_m": {"max": "low"}})"),
                "expect.height_sd_m.max", "must be a number"},
        BadCase{"expect_boolean_without_equals",
                doc_with("goal", R"({"x_m": 1})")
                        .substr(0, doc_with("goal", R"({"x_m": 1})").size() - 1) +
                    R"(, "expect": {"obstacle_crossed": {"of": "all"}}})",
                "expect.obstacle_crossed.equals", "is required"},
        BadCase{"crossing_without_goal",
                doc_with("expect", R"({"obstacle_crossed": {"equals": true}})"),
                "expect.obstacle_crossed", "goal"},
        BadCase{"goal_without_x", doc_with("goal", R"({"y_max_m": 1})"), "goal.x_m", "is required"},
        BadCase{"variance_unknown", doc_with("variance", "\"about_x\""), "variance",
                "about_y0, about_mean"}),
    [](const auto& p) { return std::string(p.param.name); });

// --- checks that need the robot, the scene and the controller -----------------------------

Error prepare_error(const std::string& text) {
  auto s = parse_scenario(text, "t");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  if (!s.ok()) return s.error();
  PrepareOptions options;
  options.asset_dir = kAssets;
  auto p = prepare_scenario(*s, options, factory());
  EXPECT_FALSE(p.ok()) << "prepared: " << text;
  return p.ok() ? Error{} : p.error();
}

std::string with_controller(const std::string& controller_json, const std::string& timeline) {
  return R"({"scene": "flat", "controller": )" + controller_json +
         R"(, "duration_s": 2, "timeline": )" + timeline + "}";
}

const std::string kStraight = R"([{"t_s": 0, "v_m_s": 0.1, "h_m": 0.1}])";

TEST(ScenarioPrepare, ThePhysicsObjectIsLaidOverTheScenes) {
  auto s = parse_scenario(doc_with("physics", R"({"axle": "hinge", "step_s": 0.0005})"), "t");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  PrepareOptions options;
  options.asset_dir = kAssets;
  auto p = prepare_scenario(*s, options, factory());
  ASSERT_TRUE(p.ok()) << p.error().describe();
  EXPECT_EQ(p->scene.physics.axle, AxleModel::hinge);
  EXPECT_DOUBLE_EQ(p->scene.physics.step_s, 0.0005);
  EXPECT_DOUBLE_EQ(p->scene.physics.erp, PhysicsParams{}.erp);  // the scene's, kept

  const Error bad = parse_error(doc_with("physics", R"({"axle": "rigid"})"));
  EXPECT_EQ(bad.field, "physics.axle");
  EXPECT_NE(bad.message.find("hinge"), std::string::npos) << bad.message;
  const Error range = parse_error(doc_with("physics", R"({"step_s": 0})"));
  EXPECT_EQ(range.field, "physics.step_s");
  const Error unknown = parse_error(doc_with("physics", R"({"gravity": 1})"));
  EXPECT_NE(unknown.describe().find("gravity"), std::string::npos) << unknown.describe();
}

TEST(ScenarioPrepare, AcceptsAGoodScenarioAndResolvesEverything) {
  auto s = parse_scenario(R"({"scene": "step-15cm", "robot": "wheg5-repo", "controller": "hopf",
                              "duration_s": 2, "timeline": [{"t_s": 0, "v_m_s": 0.1, "h_m": 0.105}]})",
                          "t");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  PrepareOptions options;
  options.asset_dir = kAssets;
  options.trials = 3;
  options.seed = 9;
  options.fidelity = Fidelity::reduced;
  auto p = prepare_scenario(*s, options, factory());
  ASSERT_TRUE(p.ok()) << p.error().describe();
  EXPECT_EQ(p->scene.name, "step-15cm");
  EXPECT_EQ(p->robot.name, "wheg5-repo");
  EXPECT_EQ(p->scenario.trials, 3);
  EXPECT_EQ(p->scenario.seed, 9U);
  EXPECT_EQ(p->fidelity, Fidelity::reduced);
}

TEST(ScenarioPrepare, RefusesAMissingScene) {
  const Error e = prepare_error(R"({"scene": "no-such-scene", "controller": "hopf",
                                    "duration_s": 2, "timeline": )" +
                                kStraight + "}");
  EXPECT_EQ(e.field, "t: scene");
  EXPECT_NE(e.message.find("known: flat"), std::string::npos) << e.describe();
}

TEST(ScenarioPrepare, RefusesAMissingRobot) {
  const Error e = prepare_error(R"({"scene": "flat", "robot": "robots/none.json",
                                    "controller": "hopf", "duration_s": 2, "timeline": )" +
                                kStraight + "}");
  EXPECT_EQ(e.field, "t: robot");
}

TEST(ScenarioPrepare, RefusesAnUnreachableHeightWithTheRange) {
  const Error e = prepare_error(with_controller(
      "\"hopf\"", R"([{"t_s": 0, "v_m_s": 0.1, "h_m": 0.1}, {"t_s": 1, "h_m": 0.2}])"));
  EXPECT_EQ(e.field, "t: timeline[1].h_m");
  EXPECT_NE(e.message.find("height range [0.0452"), std::string::npos) << e.describe();
}

TEST(ScenarioPrepare, RefusesAnUnreachableStartHeight) {
  const Error e = prepare_error(R"({"scene": "flat", "controller": "hopf", "duration_s": 2,
                                    "start": {"height_m": 0.3}, "timeline": )" +
                                kStraight + "}");
  EXPECT_EQ(e.field, "t: start.height_m");
}

TEST(ScenarioPrepare, RefusesAControllerThatIsNotInstalled) {
  const Error e = prepare_error(with_controller("\"cpg-that-is-not-there\"", kStraight));
  EXPECT_EQ(e.field.rfind("t: controller", 0), 0U) << e.describe();
  EXPECT_NE(e.message.find("no controller plugin of that name"), std::string::npos) << e.describe();
}

TEST(ScenarioPrepare, RefusesAParameterTheControllerDoesNotHave) {
  const Error e =
      prepare_error(with_controller(R"({"name": "hopf", "params": {"gain": 1}})", kStraight));
  EXPECT_EQ(e.field, "t: controller.params.gain");
  EXPECT_NE(e.message.find("no such parameter of hopf"), std::string::npos) << e.describe();
}

TEST(ScenarioPrepare, RefusesAParameterOutOfRange) {
  const Error e =
      prepare_error(with_controller(R"({"name": "hopf", "params": {"a": 1000}})", kStraight));
  EXPECT_EQ(e.field, "t: controller.params.a");
  EXPECT_NE(e.message.find("must be in [0.1, 100] 1/s"), std::string::npos) << e.describe();
}

// A controller that accepts one dt only, or refuses its parameters with a given Error.
class PickyController final : public Controller {
 public:
  explicit PickyController(double dt_s) : dt_s_(dt_s) {}
  std::string_view name() const override { return "picky"; }
  Status reset(std::uint64_t, const RobotState&) override { return {}; }
  Status update(const ControllerInput& input, HubTargets&) override {
    if (input.dt_s != dt_s_) return Error{"dt " + std::to_string(input.dt_s) + " s refused", "dt"};
    return {};
  }
  std::span<const std::string> state_names() const override { return {}; }
  std::span<const double> state_values() const override { return {}; }

 private:
  double dt_s_;
};

Expected<PreparedScenario> prepare_with(const ControllerFactory& f, double period_s) {
  auto s = parse_scenario(with_controller("\"picky\"", kStraight), "t");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
  PrepareOptions options;
  options.asset_dir = kAssets;
  options.control_period_s = period_s;
  return prepare_scenario(*s, options, f);
}

// The pre-check runs the controller at the period the trials will use, not at 50 Hz always.
TEST(ScenarioPrepare, FeedsTheControllerTheControlPeriod) {
  for (const double period_s : {0.01, 0.02, 0.005}) {
    const ControllerFactory f = [period_s](const std::string&, const ControllerParams&,
                                           const RobotDescription&) {
      return Expected<std::unique_ptr<Controller>>(std::make_unique<PickyController>(period_s));
    };
    auto p = prepare_with(f, period_s);
    EXPECT_TRUE(p.ok()) << period_s << ": " << (p.ok() ? "" : p.error().describe());
    // And a controller made for another period is refused at the first command.
    auto other = prepare_with(f, 2.0 * period_s);
    ASSERT_FALSE(other.ok());
    EXPECT_EQ(other.error().field, "t: timeline[0]");
  }
  const ControllerFactory any = [](const std::string&, const ControllerParams&,
                                   const RobotDescription&) {
    return Expected<std::unique_ptr<Controller>>(std::make_unique<PickyController>(0.0));
  };
  EXPECT_EQ(prepare_with(any, 0.0).error().field, "t: control_period_s");
}

// A factory's refusal is classified by its code, whatever its words.
TEST(ScenarioPrepare, ClassifiesTheFactorysErrorByCode) {
  const auto refusing = [](Error e) -> ControllerFactory {
    return [e](const std::string&, const ControllerParams&, const RobotDescription&) {
      return Expected<std::unique_ptr<Controller>>(e);
    };
  };
  // The plugin refused a combination of values: no parameter named, no "parameter" said.
  auto bad = prepare_with(refusing({"gains too high together", "params", "bad_parameter"}), 0.02);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "t: controller.params");
  EXPECT_EQ(bad.error().message, "gains too high together");
  auto range = prepare_with(refusing({"must be in [0, 1]", "params.k", "out_of_range"}), 0.02);
  ASSERT_FALSE(range.ok());
  EXPECT_EQ(range.error().field, "t: controller.params.k");
  // Anything else is the controller's, even when its message mentions a parameter.
  auto other =
      prepare_with(refusing({"parameter file of the robot unreadable", "x.so", "bad_robot"}), 0.02);
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.error().field, "t: controller");
  EXPECT_NE(other.error().message.find("x.so"), std::string::npos) << other.error().describe();
}

TEST(ScenarioPrepare, RefusesACommandTheControllerRefuses) {
  // Van der Pol drives straight lines only.
  const Error e = prepare_error(with_controller(
      "\"vanderpol\"", R"([{"t_s": 0, "v_m_s": 0.1, "h_m": 0.1}, {"t_s": 1, "w_rad_s": 0.2}])"));
  EXPECT_EQ(e.field, "t: timeline[1]");
  EXPECT_NE(e.message.find("vanderpol"), std::string::npos) << e.describe();
}

TEST(ScenarioFiles, LoadNamesTheFile) {
  auto s = load_scenario(kData / "tiny-pass.json");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_EQ(s->name, "tiny-pass");
  EXPECT_EQ(s->group, "data");
  const auto dir = std::filesystem::temp_directory_path() / "wheg_scenario_parse_test";
  std::filesystem::create_directories(dir);
  const auto bad = dir / "broken.json";
  std::ofstream(bad)
      << R"({"scene": "flat", "controller": "hopf", "duration_s": 1, "timeline": [{"t_s": 0, "v": 1}]})";
  auto b = load_scenario(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().field, bad.string() + ": timeline[0].v");
  auto missing = load_scenario(dir / "nope.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
}

TEST(ScenarioFiles, FolderListsItsJsonFilesSorted) {
  auto files = scenario_files(kData);
  ASSERT_TRUE(files.ok()) << files.error().describe();
  ASSERT_GE(files->size(), 3U);
  EXPECT_TRUE(std::is_sorted(files->begin(), files->end()));
  for (const auto& f : *files) EXPECT_EQ(f.extension(), ".json");
  EXPECT_FALSE(scenario_files(kData / "does-not-exist").ok());
}

TEST(TrialSeed, IsDeterministicAndDistinct) {
  EXPECT_EQ(trial_seed(1, 0), trial_seed(1, 0));
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 4; ++s) {
    for (int t = 0; t < 50; ++t) seen.insert(trial_seed(s, t));
  }
  EXPECT_EQ(seen.size(), 200U);
}

}  // namespace
}  // namespace wheg::engine
