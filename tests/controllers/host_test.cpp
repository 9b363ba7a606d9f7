// The plugin host: discovery, schema checks, refusals naming the file, runtime faults.

#include <gtest/gtest.h>

#include <filesystem>

#include <wheg/controller_api.h>

#include "test_support.hpp"

namespace wheg::test {
namespace {

namespace fs = std::filesystem;

fs::path broken(const std::string& name) {
  return fs::path(WHEG_BROKEN_PLUGIN_DIR) / name / (name + ".so");
}

// The refusal names the file and says why.
void expect_refused(const fs::path& file, const std::string& reason) {
  auto lib = controllers::load_plugin(file);
  ASSERT_FALSE(lib.ok()) << file;
  EXPECT_EQ(lib.error().field, file.string());
  EXPECT_NE(lib.error().describe().find(file.filename().string()), std::string::npos);
  EXPECT_NE(lib.error().message.find(reason), std::string::npos) << lib.error().message;
}

TEST(PluginHost, LoadsAWellFormedPlugin) {
  auto lib = controllers::load_plugin(broken("hold"));
  ASSERT_TRUE(lib.ok()) << lib.error().describe();
  const auto& info = controllers::plugin_info(**lib);
  EXPECT_EQ(info.name, "hold");
  ASSERT_EQ(info.params.size(), 1u);
  EXPECT_EQ(info.params[0].name, "gain");
  EXPECT_EQ(info.params[0].unit, "1/s");
  auto c = controllers::create_controller(*lib, paper_robot());
  ASSERT_TRUE(c.ok()) << c.error().describe();
  EXPECT_EQ((*c)->name(), "hold");
  EXPECT_EQ((*c)->state_names().size(), 2u);
  EXPECT_EQ(info.abi_version, WHEG_CONTROLLER_ABI_VERSION);
  EXPECT_FALSE(info.live_params);  // no set_params member: the table's entry is null
}

TEST(PluginHost, RefusesWrongAbiVersion) {
  expect_refused(broken("wrong_abi"),
                 "ABI version " + std::to_string(WHEG_CONTROLLER_ABI_VERSION + 1) +
                     ", this host speaks 1 to " + std::to_string(WHEG_CONTROLLER_ABI_VERSION));
}

TEST(PluginHost, RefusesAVersion2TableOfVersion1Size) {
  expect_refused(broken("short_table"),
                 "plugin table is " + std::to_string(WHEG_CONTROLLER_PLUGIN_V1_SIZE) +
                     " bytes, ABI 2 needs " + std::to_string(sizeof(wheg_controller_plugin)));
}

// A plugin built against the version 1 header loads and runs; its parameters cannot change
// live (the session then makes a new controller), even though its class has set_params.
TEST(PluginHost, LoadsAVersion1PluginWhoseParametersChangeOnlyByRecreating) {
  auto lib = controllers::load_plugin(broken("v1_hold"));
  ASSERT_TRUE(lib.ok()) << lib.error().describe();
  const auto& info = controllers::plugin_info(**lib);
  EXPECT_EQ(info.abi_version, 1u);
  EXPECT_FALSE(info.live_params);
  auto c = controllers::create_controller(*lib, paper_robot(), {{"gain", 2.0}});
  ASSERT_TRUE(c.ok()) << c.error().describe();
  RobotState state;
  HubTargets t;
  ASSERT_TRUE((*c)->reset(1, state));
  ASSERT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
  EXPECT_EQ((*c)->state_values()[1], 2.0);
  const Status s = (*c)->set_params({{"gain", 3.0}});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, "unsupported");
  EXPECT_NE(s.error().message.find("ABI 1"), std::string::npos) << s.error().message;
  ASSERT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
  EXPECT_EQ((*c)->state_values()[1], 2.0);  // unchanged: set_params was not called
  // A range error is still a range error, whatever the version.
  EXPECT_EQ((*c)->set_params({{"gain", 11.0}}).error().code, "out_of_range");
}

TEST(PluginHost, SetParamsChangesTheLiveInstanceAndKeepsItsState) {
  auto lib = controllers::load_plugin(broken("picky"));
  ASSERT_TRUE(lib.ok()) << lib.error().describe();
  EXPECT_TRUE(controllers::plugin_info(**lib).live_params);
  auto c = controllers::create_controller(*lib, paper_robot());
  ASSERT_TRUE(c.ok()) << c.error().describe();
  RobotState state;
  HubTargets t;
  ASSERT_TRUE((*c)->reset(1, state));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
  ASSERT_TRUE((*c)->set_params({{"gain", 4.0}}));
  ASSERT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
  EXPECT_EQ((*c)->state_values()[0], 4.0);  // the tick count went on: no reset
  EXPECT_EQ((*c)->state_values()[1], 4.0);
}

TEST(PluginHost, SetParamsRefusalsCarryACodeAndKeepTheOldValues) {
  auto lib = controllers::load_plugin(broken("picky"));
  ASSERT_TRUE(lib.ok());
  auto c = controllers::create_controller(*lib, paper_robot(), {{"gain", 2.0}});
  ASSERT_TRUE(c.ok()) << c.error().describe();
  RobotState state;
  HubTargets t;
  ASSERT_TRUE((*c)->reset(1, state));
  const Status refused = (*c)->set_params({{"gain", 6.0}});  // in range, refused by the plugin
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, "bad_parameter");
  EXPECT_EQ(refused.error().field, "params");
  EXPECT_NE(refused.error().message.find("gain 6 above 5"), std::string::npos)
      << refused.error().message;
  const Status range = (*c)->set_params({{"gain", 10.5}});
  ASSERT_FALSE(range);
  EXPECT_EQ(range.error().code, "out_of_range");
  EXPECT_EQ(range.error().field, "params.gain");
  const Status unknown = (*c)->set_params({{"gian", 1.0}});
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, "unknown_name");
  EXPECT_EQ(unknown.error().field, "params.gian");
  // Still running, with the values it had.
  ASSERT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
  EXPECT_EQ((*c)->state_values()[1], 2.0);
  // A plugin without set_params says so with the code the sessions fall back on.
  auto hold =
      controllers::create_controller(*controllers::load_plugin(broken("hold")), paper_robot());
  ASSERT_TRUE(hold.ok());
  EXPECT_EQ((*hold)->set_params({{"gain", 2.0}}).error().code, "unsupported");
}

TEST(PluginHost, CreateRefusalsCarryACode) {
  auto lib = controllers::load_plugin(broken("picky"));
  ASSERT_TRUE(lib.ok());
  auto refused = controllers::create_controller(*lib, paper_robot(), {{"gain", 9.0}});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "bad_parameter");
  EXPECT_NE(refused.error().message.find("gain above 8"), std::string::npos)
      << refused.error().message;
}

TEST(PluginHost, RefusesMissingEntryPoint) {
  expect_refused(broken("no_entry"), "missing entry point wheg_controller_plugin_entry");
}

TEST(PluginHost, RefusesADefaultOutsideItsRange) {
  expect_refused(broken("bad_default"), "out of its range");
}

TEST(PluginHost, RefusesAFileThatIsNotALibrary) {
  const fs::path file = fs::path(::testing::TempDir()) / "not_a_plugin.so";
  {
    std::FILE* f = std::fopen(file.c_str(), "w");
    std::fputs("hello", f);
    std::fclose(f);
  }
  expect_refused(file, "cannot load");
  expect_refused(fs::path(::testing::TempDir()) / "missing.so", "no such file");
}

TEST(PluginHost, RefusesADuplicateName) {
  const auto registry = controllers::Registry::scan(
      {WHEG_PLUGIN_DIR, fs::path(WHEG_BROKEN_PLUGIN_DIR) / "duplicate_name"});
  ASSERT_NE(registry.find("kuramoto"), nullptr);
  EXPECT_EQ(registry.find("kuramoto")->file.parent_path(), fs::path(WHEG_PLUGIN_DIR));
  ASSERT_EQ(registry.refused().size(), 1u);
  const Error& e = registry.refused()[0];
  EXPECT_EQ(e.field, broken("duplicate_name").string());
  EXPECT_NE(e.message.find("duplicate controller name 'kuramoto'"), std::string::npos) << e.message;
}

TEST(PluginHost, ReportsAMissingFolder) {
  const auto registry = controllers::Registry::scan({"/nonexistent/wheg/plugins"});
  ASSERT_EQ(registry.refused().size(), 1u);
  EXPECT_EQ(registry.refused()[0].field, "/nonexistent/wheg/plugins");
}

// The one check of core (validate_params): the same field, text and code as net/ and the
// sessions give.
TEST(PluginHost, RefusesParametersOutOfRangeOrUnknown) {
  auto bad = builtin_registry().create("kuramoto", paper_robot(), {{"a_r", 1000.0}});
  ASSERT_FALSE(bad.ok());
  const ParamSpec* a_r = find_param(*builtin_registry().find("kuramoto"), "a_r");
  ASSERT_NE(a_r, nullptr);
  const Status expected = validate_param(*a_r, 1000.0);
  ASSERT_FALSE(expected);
  EXPECT_EQ(bad.error().field, "params.a_r");
  EXPECT_EQ(bad.error().code, "out_of_range");
  EXPECT_EQ(bad.error().message, expected.error().message);
  EXPECT_NE(bad.error().message.find("[0.1, 200] 1/s"), std::string::npos) << bad.error().message;
  auto unknown = builtin_registry().create("kuramoto", paper_robot(), {{"a_q", 1.0}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, "unknown_name");
  EXPECT_EQ(unknown.error().field, "params.a_q");
  EXPECT_NE(unknown.error().message.find("kuramoto"), std::string::npos);
  auto none = builtin_registry().create("nonesuch", paper_robot());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("kuramoto"), std::string::npos);  // lists what exists
  auto good = builtin_registry().create("kuramoto", paper_robot(), {{"a_r", 10.0}});
  EXPECT_TRUE(good.ok());
}

// Runs `file`'s plugin for ten ticks; returns the first failed status.
Status drive(const fs::path& file, int* ok_ticks) {
  auto lib = controllers::load_plugin(file);
  if (!lib) return lib.error();
  auto c = controllers::create_controller(*lib, paper_robot());
  if (!c) return c.error();
  RobotState state;
  if (auto s = (*c)->reset(1, state); !s) return s;
  HubTargets t;
  *ok_ticks = 0;
  for (int k = 0; k < 10; ++k) {
    if (auto s = (*c)->update({0.02, DriveCommand{}, state}, t); !s) {
      // Stopped: later ticks give the same error without calling the plugin.
      auto again = (*c)->update({0.02, DriveCommand{}, state}, t);
      EXPECT_FALSE(again);
      if (!again) {
        EXPECT_EQ(again.error().message, s.error().message);
      }
      return s;
    }
    ++*ok_ticks;
  }
  return {};
}

TEST(PluginHost, StopsAControllerWhoseUpdateThrowsThroughTheCBoundary) {
  int ticks = -1;
  const Status s = drive(broken("raw_throw"), &ticks);
  ASSERT_FALSE(s);
  EXPECT_EQ(ticks, 0);
  EXPECT_EQ(s.error().field, broken("raw_throw").string());
  EXPECT_NE(s.error().message.find("exception"), std::string::npos) << s.error().message;
}

TEST(PluginHost, WrapperTurnsAnExceptionIntoAnError) {
  int ticks = -1;
  const Status s = drive(broken("wrapped_throw"), &ticks);
  ASSERT_FALSE(s);
  EXPECT_EQ(ticks, 2);
  EXPECT_EQ(s.error().field, broken("wrapped_throw").string());
  EXPECT_NE(s.error().message.find("wrapped plugin blew up"), std::string::npos)
      << s.error().message;
}

TEST(PluginHost, StopsAControllerWithANonFiniteTarget) {
  int ticks = -1;
  const Status s = drive(broken("nan_output"), &ticks);
  ASSERT_FALSE(s);
  EXPECT_EQ(ticks, 2);
  EXPECT_EQ(s.error().field, broken("nan_output").string());
  EXPECT_NE(s.error().message.find("non-finite target for hub 3"), std::string::npos)
      << s.error().message;
}

TEST(PluginHost, ResetRevivesAStoppedController) {
  auto lib = controllers::load_plugin(broken("nan_output"));
  ASSERT_TRUE(lib.ok());
  auto c = controllers::create_controller(*lib, paper_robot());
  ASSERT_TRUE(c.ok());
  RobotState state;
  HubTargets t;
  ASSERT_TRUE((*c)->reset(1, state));
  for (int k = 0; k < 3; ++k) (void)(*c)->update({0.02, DriveCommand{}, state}, t);
  EXPECT_FALSE((*c)->update({0.02, DriveCommand{}, state}, t));
  ASSERT_TRUE((*c)->reset(1, state));
  EXPECT_TRUE((*c)->update({0.02, DriveCommand{}, state}, t));
}

TEST(PluginHost, RobotFactsComeFromTheKinematics) {
  auto facts = controllers::robot_facts(paper_robot());
  ASSERT_TRUE(facts.ok());
  const auto& w = paper_robot().wheels[0];
  const auto range = kin::height_range(w.four_bar, w.n_arcs);
  EXPECT_DOUBLE_EQ(facts->height_min_m, range.min_m);
  EXPECT_DOUBLE_EQ(facts->height_max_m, range.max_m);
  EXPECT_DOUBLE_EQ(facts->half_track_m, 0.5 * paper_robot().track_width_m);
  EXPECT_EQ(facts->n_arcs[2], 5);
  EXPECT_DOUBLE_EQ(facts->rolling_offset_rad[1], kin::rolling_offset_rad(w.four_bar));
}

TEST(PluginHost, ParsesParameterLists) {
  auto p = controllers::parse_param_list("a_r=10,k_omega=2.5");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->size(), 2u);
  EXPECT_DOUBLE_EQ(p->at("k_omega"), 2.5);
  EXPECT_FALSE(controllers::parse_param_list("a_r").ok());
  EXPECT_FALSE(controllers::parse_param_list("a_r=x").ok());
  EXPECT_TRUE(controllers::parse_param_list("").ok());
}

}  // namespace
}  // namespace wheg::test
