// Controller::set_params on the built-in plugins (ABI 2): new values on the running instance,
// the oscillators carrying on where they were.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_support.hpp"

namespace wheg::test {
namespace {

const DriveCommand kCruise{0.15, 0.0, 0.10, WheelMode::legged};
const DriveCommand kFaster{0.30, 0.0, 0.10, WheelMode::legged};

// A controller driven offline, the targets fed back as the measured hubs.
struct Drive {
  std::unique_ptr<Controller> c;
  RobotState state = collapsed_start();

  Drive(const std::string& name, std::uint64_t seed) : c(make(name)) {
    EXPECT_TRUE(c && c->reset(seed, state));
  }
  void ticks(const DriveCommand& command, int n) {
    for (int k = 0; k < n; ++k) {
      HubTargets t;
      const Status s = c->update({0.02, command, state}, t);
      ASSERT_TRUE(s) << s.error().describe();
      state.t_s += 0.02;
      for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h] = {t.pos_rad[h], t.vel_rad_s[h]};
    }
  }
  double value(const std::string& name) const {
    const auto names = c->state_names();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return c->state_values()[i];
    }
    ADD_FAILURE() << "no state " << name;
    return 0.0;
  }
  double phase(std::size_t w) const { return value("phase_" + std::to_string(w) + "_rad"); }
  double freq(std::size_t w) const { return value("freq_" + std::to_string(w) + "_rad_s"); }
};

class LiveParams : public ::testing::TestWithParam<const char*> {};
class LiveGain : public ::testing::TestWithParam<const char*> {};

// A new value of the first parameter: accepted, and the phases go on from where they were,
// level with a twin that kept the old value (a reset would draw them anew from the seed and
// start again from the measured hubs).
TEST_P(LiveParams, PhasesCarryOnThroughTheChange) {
  const std::string name = GetParam();
  const auto* info = builtin_registry().find(name);
  ASSERT_NE(info, nullptr);
  const ParamSpec& p = info->params.front();
  const double other = p.default_value == p.max ? p.min : 0.5 * (p.default_value + p.max);
  Drive a(name, 5);
  Drive b(name, 5);
  a.ticks(kCruise, 150);
  b.ticks(kCruise, 150);
  const std::vector<double> before(b.c->state_values().begin(), b.c->state_values().end());
  ASSERT_TRUE(b.c->set_params({{p.name, other}})) << name;
  const std::vector<double> at(b.c->state_values().begin(), b.c->state_values().end());
  EXPECT_EQ(at, before) << "set_params must not touch the state";
  a.ticks(kCruise, 1);
  b.ticks(kCruise, 1);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    EXPECT_GT(std::fabs(b.phase(w) - before[w]), 0.0) << name << " wheel " << w;
    // The new gain changes the phase only at second order within one tick.
    EXPECT_NEAR(b.phase(w), a.phase(w), 0.01) << name << " wheel " << w;
  }
}

INSTANTIATE_TEST_SUITE_P(All, LiveParams,
                         ::testing::Values("direct", "kuramoto", "hopf", "vanderpol"));

// Twins from the same seed; at the change B's k_omega drops from 5 to 0.1 and the command
// doubles. At the change B's phases are A's (no reset); afterwards A's frequency follows the
// new command within 0.4 s and B's hardly moves: the new gain acts.
TEST_P(LiveGain, TheNewGainActsOnTheRunningOscillators) {
  const std::string name = GetParam();
  Drive a(name, 3);
  Drive b(name, 3);
  a.ticks(kCruise, 200);
  b.ticks(kCruise, 200);
  const double omega0 = a.value("omega_0_rad_s");
  ASSERT_TRUE(b.c->set_params({{"k_omega", 0.1}}));
  a.ticks(kFaster, 1);
  b.ticks(kFaster, 1);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    // k_omega acts on the phase at second order: 5 (omega* - omega) dt^2 / 2 = 0.004 rad.
    EXPECT_NEAR(b.phase(w), a.phase(w), 0.01) << name << " wheel " << w;
  }
  a.ticks(kFaster, 19);
  b.ticks(kFaster, 19);
  const double omega_star = 2.0 * omega0;  // (N/2) v / h doubles with v
  const double rise_a = (a.value("omega_0_rad_s") - omega0) / (omega_star - omega0);
  const double rise_b = (b.value("omega_0_rad_s") - omega0) / (omega_star - omega0);
  EXPECT_GT(rise_a, 0.7) << name;  // 1 - exp(-5 * 0.4) = 0.86
  EXPECT_LT(rise_b, 0.1) << name;  // 1 - exp(-0.1 * 0.4) = 0.04
}

INSTANTIATE_TEST_SUITE_P(Cpgs, LiveGain, ::testing::Values("kuramoto", "hopf", "vanderpol"));

// Hopf: a larger mu moves the limit cycle out; the oscillators relax onto it with their phases.
TEST(LiveParamsHopf, MuMovesTheLimitCycleWithoutAReset) {
  Drive a("hopf", 2);
  Drive b("hopf", 2);
  a.ticks(kCruise, 2000);  // 40 s: locked
  b.ticks(kCruise, 2000);
  const double r0 = a.value("radius_0");
  ASSERT_TRUE(b.c->set_params({{"mu", 2.0}}));
  a.ticks(kCruise, 150);
  b.ticks(kCruise, 150);
  EXPECT_NEAR(a.value("radius_0"), r0, 0.05);
  EXPECT_GT(b.value("radius_0"), 1.8);  // r^2 -> mu^2 + 3 k / a = 4.6
  // Still locked to the quarter-cycle offsets it had: the network was not restarted.
  for (std::size_t w = 1; w < kWheelCount; ++w) {
    EXPECT_NEAR(wrap_sym(b.phase(w) - b.phase(0) - 0.5 * kPi * static_cast<double>(w), 2 * kPi),
                0.0, 0.05)
        << "wheel " << w;
  }
}

}  // namespace
}  // namespace wheg::test
