// Behaviour of the built-in controllers, loaded as plugins from the build's plugin folder.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iostream>

#include "test_support.hpp"

namespace wheg::test {
namespace {

const DriveCommand kStraight{0.15, 0.0, 0.10, WheelMode::legged};
const DriveCommand kTurn{0.15, 0.15, 0.10, WheelMode::legged};

class EveryController : public ::testing::TestWithParam<const char*> {};
class SteeringController : public ::testing::TestWithParam<const char*> {};
class NetworkController : public ::testing::TestWithParam<const char*> {};

TEST(BuiltinControllers, AllFourAreFound) {
  for (const char* name : {"direct", "kuramoto", "hopf", "vanderpol"}) {
    const auto* info = builtin_registry().find(name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_FALSE(info->params.empty()) << name;
    EXPECT_EQ(info->state_names[0], "phase_0_rad") << name;
  }
  EXPECT_TRUE(builtin_registry().refused().empty())
      << builtin_registry().refused().front().describe();
}

// facts 3.7 and the brief: every wheel turns at v / h.
TEST_P(SteeringController, StraightLineWheelRateIsVOverH) {
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  const Trace r = run(*c, kStraight, 40.0);
  ASSERT_TRUE(r.status) << r.status.error().describe();
  const double expected = kStraight.v_m_s / kStraight.h_m;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    EXPECT_NEAR(r.wheel_rate(w, 10.0), expected, 0.005 * expected) << GetParam() << " wheel " << w;
  }
}

// v / w = 1 m: left (v - w L1) / h, right (v + w L1) / h, radius L1 (wR + wL) / (wR - wL).
TEST_P(SteeringController, TurningGivesPathRadiusVOverW) {
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  const Trace r = run(*c, kTurn, 40.0);
  ASSERT_TRUE(r.status) << r.status.error().describe();
  const double l1 = paper_robot().half_track_m();
  for (std::size_t front_or_rear : {0u, 2u}) {
    const double left = r.wheel_rate(front_or_rear, 10.0);
    const double right = r.wheel_rate(front_or_rear + 1, 10.0);
    EXPECT_NEAR(left, (kTurn.v_m_s - kTurn.w_rad_s * l1) / kTurn.h_m, 0.005 * left);
    EXPECT_NEAR(right, (kTurn.v_m_s + kTurn.w_rad_s * l1) / kTurn.h_m, 0.005 * right);
    const double radius_m = l1 * (right + left) / (right - left);
    EXPECT_NEAR(radius_m, kTurn.v_m_s / kTurn.w_rad_s, 0.005) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(Steering, SteeringController,
                         ::testing::Values("direct", "kuramoto", "hopf"));

// Psi_bias starts at the quarter-cycle matrix: phi_j - phi_0 -> (pi / 2) j.
TEST_P(NetworkController, SettlesToQuarterCycleOffsets) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    auto c = make(GetParam());
    ASSERT_TRUE(c);
    const Trace r = run(*c, {{kStraight, 40.0}}, 0.02, seed);
    ASSERT_TRUE(r.status) << r.status.error().describe();
    const std::size_t last = r.samples.size() - 1;
    const double phi0 = r.value(last, "phase_0_rad");
    for (std::size_t j = 1; j < kWheelCount; ++j) {
      const double offset = r.value(last, "phase_" + std::to_string(j) + "_rad") - phi0;
      EXPECT_NEAR(wrap_sym(offset - 0.5 * kPi * static_cast<double>(j), 2.0 * kPi), 0.0, 0.01)
          << GetParam() << " seed " << seed << " wheel " << j;
    }
  }
}

// While turning the offsets between the sides drift exactly as the frequencies differ.
TEST_P(NetworkController, TurningKeepsSameSideOffsets) {
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  const Trace r = run(*c, kTurn, 40.0);
  ASSERT_TRUE(r.status);
  const std::size_t last = r.samples.size() - 1;
  // Wheels 0 and 2 are both left: their bias stays pi.
  const double left = r.value(last, "phase_2_rad") - r.value(last, "phase_0_rad");
  EXPECT_NEAR(wrap_sym(left - kPi, 2.0 * kPi), 0.0, 0.01) << GetParam();
  const double right = r.value(last, "phase_3_rad") - r.value(last, "phase_1_rad");
  EXPECT_NEAR(wrap_sym(right - kPi, 2.0 * kPi), 0.0, 0.01) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Networks, NetworkController, ::testing::Values("kuramoto", "hopf"));

// The paper's observation (facts 3.11): a stable rhythm, reached after a long transient.
TEST(VanDerPol, ReachesAStableRhythm) {
  auto c = make("vanderpol");
  ASSERT_TRUE(c);
  const Trace r = run(*c, kStraight, 120.0);
  ASSERT_TRUE(r.status) << r.status.error().describe();
  // Bounded amplitude over the last 40 s, and the same period cycle after cycle.
  const std::size_t n = r.samples.size();
  const std::size_t from = n - static_cast<std::size_t>(40.0 / r.dt_s);
  std::vector<double> crossings;
  double x_max = 0.0;
  for (std::size_t k = from; k < n; ++k) {
    x_max = std::max(x_max, std::fabs(r.value(k, "x_0")));
    const double a = r.value(k - 1, "phase_0_rad") / (2.0 * kPi);
    const double b = r.value(k, "phase_0_rad") / (2.0 * kPi);
    if (std::floor(b) > std::floor(a)) crossings.push_back(static_cast<double>(k) * r.dt_s);
  }
  EXPECT_LT(x_max, 4.0);
  EXPECT_GT(x_max, 1.0);
  ASSERT_GE(crossings.size(), 4u);
  std::vector<double> periods;
  for (std::size_t i = 1; i < crossings.size(); ++i)
    periods.push_back(crossings[i] - crossings[i - 1]);
  const auto [lo, hi] = std::minmax_element(periods.begin(), periods.end());
  EXPECT_LT(*hi - *lo, 2.5 * r.dt_s) << "period varies";

  const double v_over_h = kStraight.v_m_s / kStraight.h_m;
  std::cout << "[ vanderpol ] after 120 s: period " << periods.back() << " s, max |x| " << x_max
            << ", wheel rates";
  for (std::size_t w = 0; w < kWheelCount; ++w) std::cout << " " << r.wheel_rate(w, 40.0);
  std::cout << " rad/s (v/h = " << v_over_h << ", ratio " << r.wheel_rate(0, 40.0) / v_over_h
            << "), phase offsets from wheel 0:";
  const double phi0 = r.value(n - 1, "phase_0_rad");
  for (std::size_t w = 1; w < kWheelCount; ++w) {
    std::cout << " "
              << wrap_sym(r.value(n - 1, "phase_" + std::to_string(w) + "_rad") - phi0, 2 * kPi);
  }
  std::cout << " rad\n";
  // Every wheel at the same mean rate (the network is locked), positive and near v / h.
  for (std::size_t w = 1; w < kWheelCount; ++w) {
    EXPECT_NEAR(r.wheel_rate(w, 40.0), r.wheel_rate(0, 40.0), 0.01 * r.wheel_rate(0, 40.0));
  }
  EXPECT_GT(r.wheel_rate(0, 40.0), 0.5 * v_over_h);
  EXPECT_LT(r.wheel_rate(0, 40.0), 1.5 * v_over_h);
}

// What the network settles to depends on the seed: either all four in phase (x_a = 0.4 x,
// a slower rhythm) or two anti-phase pairs (x_a = 1.2 x). A perfect anti-phase pair sums to
// zero, so the two pairs hardly act on each other and their relative phase drifts slowly.
TEST(VanDerPol, SettlesInPhaseOrInTwoAntiPhasePairs) {
  int in_phase = 0;
  int pairs = 0;
  const double v_over_h = kStraight.v_m_s / kStraight.h_m;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    auto c = make("vanderpol");
    ASSERT_TRUE(c);
    const Trace r = run(*c, {{kStraight, 120.0}}, 0.02, seed);
    ASSERT_TRUE(r.status);
    const std::size_t last = r.samples.size() - 1;
    std::array<double, kWheelCount> phi{};
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      phi[w] = r.value(last, "phase_" + std::to_string(w) + "_rad");
    }
    const auto offset = [&](std::size_t i, std::size_t j) {
      return std::fabs(wrap_sym(phi[j] - phi[i], 2.0 * kPi));
    };
    bool all_in_phase = true;
    for (std::size_t w = 1; w < kWheelCount; ++w) all_in_phase &= offset(0, w) < 0.02;
    if (all_in_phase) {
      ++in_phase;
      EXPECT_NEAR(r.wheel_rate(0, 40.0) / v_over_h, 0.51, 0.02) << "seed " << seed;
      continue;
    }
    // Every wheel has exactly one partner half a cycle away.
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      int partners = 0;
      for (std::size_t j = 0; j < kWheelCount; ++j) partners += j != i && offset(i, j) > kPi - 0.02;
      EXPECT_EQ(partners, 1) << "seed " << seed << " wheel " << i;
    }
    EXPECT_NEAR(r.wheel_rate(0, 40.0) / v_over_h, 1.006, 0.01) << "seed " << seed;
    ++pairs;
  }
  std::cout << "[ vanderpol ] seeds 1-8 after 120 s: " << in_phase << " in phase, " << pairs
            << " in two anti-phase pairs\n";
}

TEST(VanDerPol, RefusesTurningAndReverse) {
  auto c = make("vanderpol");
  ASSERT_TRUE(c);
  const Trace turn = run(*c, kTurn, 1.0);
  ASSERT_FALSE(turn.status);
  EXPECT_NE(turn.status.error().message.find("straight"), std::string::npos)
      << turn.status.error().describe();
  EXPECT_EQ(turn.status.error().field, "command");
  const Trace back = run(*c, DriveCommand{-0.1, 0.0, 0.1, WheelMode::legged}, 1.0);
  ASSERT_FALSE(back.status);
  // A refusal leaves the controller usable for a valid command.
  const Trace ok = run(*c, kStraight, 1.0);
  EXPECT_TRUE(ok.status);
}

TEST_P(EveryController, ExtensionStaysInTheReachableRange) {
  const auto& fb = paper_robot().wheels[0].four_bar;
  const kin::HeightRange range = kin::height_range(fb, paper_robot().wheels[0].n_arcs);
  const kin::WorkingRange work = kin::working_range(fb);
  const double e_lo = std::min(work.offset_at_reach_min_rad, work.offset_at_reach_max_rad);
  const double e_hi = std::max(work.offset_at_reach_min_rad, work.offset_at_reach_max_rad);
  for (int k = 0; k <= 6; ++k) {
    const double h = range.min_m + (range.max_m - range.min_m) * k / 6.0;
    auto c = make(GetParam());
    ASSERT_TRUE(c);
    const Trace r = run(*c,
                        {{DriveCommand{0.1, 0.0, h, WheelMode::rolling}, 1.0},
                         {DriveCommand{0.1, 0.0, h, WheelMode::legged}, 6.0}},
                        0.02, 5);
    ASSERT_TRUE(r.status) << GetParam() << " h " << h << ": " << r.status.error().describe();
    for (const auto& s : r.samples) {
      for (std::size_t w = 0; w < kWheelCount; ++w) {
        const double e = s.targets.pos_rad[inner_hub(w)] - s.targets.pos_rad[outer_hub(w)];
        ASSERT_GE(e, e_lo - 1e-9) << GetParam() << " h " << h;
        ASSERT_LE(e, e_hi + 1e-9) << GetParam() << " h " << h;
      }
    }
  }
}

TEST_P(EveryController, RefusesAHeightOutsideTheRangeAndSaysIt) {
  const auto& w0 = paper_robot().wheels[0];
  const kin::HeightRange range = kin::height_range(w0.four_bar, w0.n_arcs);
  for (double h : {range.max_m + 0.005, range.min_m - 0.005}) {
    for (WheelMode mode : {WheelMode::legged, WheelMode::rolling}) {
      auto c = make(GetParam());
      ASSERT_TRUE(c);
      const Trace r = run(*c, DriveCommand{0.1, 0.0, h, mode}, 0.1);
      ASSERT_FALSE(r.status) << GetParam() << " accepted h " << h;
      const std::string text = r.status.error().message;
      char lo[32], hi[32];
      std::snprintf(lo, sizeof lo, "%.4f", range.min_m);
      std::snprintf(hi, sizeof hi, "%.4f", range.max_m);
      EXPECT_NE(text.find(lo), std::string::npos) << text;
      EXPECT_NE(text.find(hi), std::string::npos) << text;
    }
  }
}

// rolling -> legged -> new h -> rolling: no jump in any hub target.
TEST_P(EveryController, ModeAndHeightChangesBlendWithoutJumps) {
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  const double v = 0.15;
  const Trace r = run(*c,
                      {{DriveCommand{v, 0.0, 0.10, WheelMode::rolling}, 3.0},
                       {DriveCommand{v, 0.0, 0.10, WheelMode::legged}, 4.0},
                       {DriveCommand{v, 0.0, 0.08, WheelMode::legged}, 4.0},
                       {DriveCommand{v, 0.0, 0.08, WheelMode::rolling}, 3.0}},
                      0.02, 3);
  ASSERT_TRUE(r.status) << r.status.error().describe();
  // Without blending the inner hub would jump by |X - rolling offset| at the mode change.
  const auto& fb = paper_robot().wheels[0].four_bar;
  const auto ext = kin::extension_for_height(fb, paper_robot().wheels[0].n_arcs, 0.10);
  ASSERT_TRUE(ext);
  const double unblended =
      std::fabs(ext->offset_at_max_extension_rad - kin::rolling_offset_rad(fb));
  ASSERT_GT(unblended, 0.1);
  // Largest step of any hub target per tick, over the whole run and over the settled last
  // second of each segment (before the next change).
  const auto step_at = [&](std::size_t k) {
    double m = 0.0;
    for (std::size_t h = 0; h < kHubCount; ++h) {
      m = std::max(
          m, std::fabs(r.samples[k].targets.pos_rad[h] - r.samples[k - 1].targets.pos_rad[h]));
    }
    return m;
  };
  double worst = 0.0;
  double settled = 0.0;
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    worst = std::max(worst, step_at(k));
    const double t = static_cast<double>(k) * r.dt_s;
    for (double change : {3.0, 7.0, 11.0, 14.0}) {
      if (t > change - 1.0 && t < change) settled = std::max(settled, step_at(k));
    }
  }
  // A change may add a little to the steady per-tick motion (v / rolling radius * dt =
  // 0.04 rad for the uniform-phase models; more for vanderpol, whose relaxation phase runs
  // unevenly), never a jump.
  EXPECT_LT(worst, settled + 0.03) << GetParam() << " (unblended jump " << unblended << " rad)";
  EXPECT_LT(worst, 0.2) << GetParam();
  std::cout << "[ " << GetParam() << " ] largest target step per tick: " << worst
            << " rad (settled " << settled << ", unblended mode change " << unblended << ")\n";
}

// The first targets start where the hubs are, whatever the drawn phases.
TEST_P(EveryController, FirstTargetsStartAtTheMeasuredHubs) {
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  RobotState start = collapsed_start();
  for (std::size_t h = 0; h < kHubCount; ++h) start.hubs[h].pos_rad += 0.3 * static_cast<double>(h);
  const Trace r = run(*c, {{kStraight, 0.02}}, 0.02, 11, start);
  ASSERT_TRUE(r.status);
  for (std::size_t h = 0; h < kHubCount; ++h) {
    EXPECT_NEAR(r.samples[0].targets.pos_rad[h], start.hubs[h].pos_rad, 0.05)
        << GetParam() << " hub " << h;
  }
}

// Halving dt changes the steady-state frequency by less than 0.1 %, with one substep per tick.
TEST_P(EveryController, HalvingDtKeepsTheFrequency) {
  const std::string name = GetParam();
  const ControllerParams params =
      name == "direct" ? ControllerParams{} : ControllerParams{{"max_step_s", 0.05}};
  const double duration = name == "vanderpol" ? 120.0 : 40.0;
  std::array<double, 2> freq{};
  for (int k = 0; k < 2; ++k) {
    auto c = make(name, params);
    ASSERT_TRUE(c);
    const double dt = k == 0 ? 0.02 : 0.01;
    const Trace r = run(*c, kStraight, duration, dt, 4);
    ASSERT_TRUE(r.status);
    freq[static_cast<std::size_t>(k)] = r.phase_rate(0, 20.0);
  }
  EXPECT_NEAR(freq[1], freq[0], 0.001 * std::fabs(freq[0])) << name;
}

// Same seed, same bits; another seed, other initial phases.
TEST_P(EveryController, DeterministicForASeed) {
  const auto once = [&](std::uint64_t seed) {
    auto c = make(GetParam());
    return run(*c, {{kStraight, 5.0}, {DriveCommand{0.1, 0.0, 0.09, WheelMode::rolling}, 2.0}},
               0.02, seed);
  };
  const Trace a = once(7);
  const Trace b = once(7);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(0, std::memcmp(&a.samples[k].targets, &b.samples[k].targets, sizeof(HubTargets)))
        << "tick " << k;
    ASSERT_EQ(0, std::memcmp(a.samples[k].state.data(), b.samples[k].state.data(),
                             a.samples[k].state.size() * sizeof(double)));
  }
  if (std::string(GetParam()) != "direct") {  // direct has no oscillator to draw
    const Trace other = once(8);
    EXPECT_NE(a.value(0, "phase_0_rad"), other.value(0, "phase_0_rad"));
  }
}

// facts 3.10: minimum extension when a tip is straight below the wheel centre. In steady
// state the extension is exactly X - R |cos((N/2)(theta - theta_below))|, the rectified
// output aligned so that its peak (offset_below) falls when a tip is below and X at the
// stance ends.
TEST_P(NetworkController, MinimumExtensionWhenATipIsBelow) {
  const auto& wheel = paper_robot().wheels[0];
  const auto ext = kin::extension_for_height(wheel.four_bar, wheel.n_arcs, kStraight.h_m);
  ASSERT_TRUE(ext);
  const auto hubs =
      kin::arc_ik(wheel.four_bar, {0.0, -(kStraight.h_m - wheel.four_bar.tip_radius_m)});
  ASSERT_TRUE(hubs);
  EXPECT_NEAR(hubs->offset_rad(), ext->offset_below_rad, 1e-9);
  const double half_n = 0.5 * wheel.n_arcs;
  auto c = make(GetParam());
  ASSERT_TRUE(c);
  const Trace r = run(*c, kStraight, 30.0);
  ASSERT_TRUE(r.status);
  double worst = 0.0;
  for (std::size_t k = r.samples.size() - 250; k < r.samples.size(); ++k) {
    const auto& t = r.samples[k].targets;
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      const double from_below = t.pos_rad[outer_hub(w)] - hubs->outer_rad;
      const double expected = ext->offset_at_max_extension_rad -
                              ext->amplitude_rad * std::fabs(std::cos(half_n * from_below));
      const double e = t.pos_rad[inner_hub(w)] - t.pos_rad[outer_hub(w)];
      worst = std::max(worst, std::fabs(e - expected));
    }
  }
  EXPECT_LT(worst, 1e-3 * std::fabs(ext->amplitude_rad)) << GetParam();
}

TEST(VanDerPol, ExtensionPeaksWhenATipIsBelow) {
  const auto& wheel = paper_robot().wheels[0];
  const auto ext = kin::extension_for_height(wheel.four_bar, wheel.n_arcs, kStraight.h_m);
  const auto hubs =
      kin::arc_ik(wheel.four_bar, {0.0, -(kStraight.h_m - wheel.four_bar.tip_radius_m)});
  ASSERT_TRUE(ext && hubs);
  const double step = 2.0 * kPi / wheel.n_arcs;
  auto c = make("vanderpol");
  const Trace r = run(*c, kStraight, 60.0, 0.005);
  ASSERT_TRUE(r.status);
  // The deepest modulation of the cycle sits where a tip is below; none at the stance ends.
  double deepest = 0.0;
  double at_deepest = 0.0;
  double at_ends = 0.0;
  for (std::size_t k = r.samples.size() - 2000; k < r.samples.size(); ++k) {
    const auto& t = r.samples[k].targets;
    const double from_below = wrap_sym(t.pos_rad[0] - hubs->outer_rad, step);
    const double depth = std::fabs(t.pos_rad[1] - t.pos_rad[0] - ext->offset_at_max_extension_rad);
    if (depth > deepest) {
      deepest = depth;
      at_deepest = from_below;
    }
    if (std::fabs(std::fabs(from_below) - 0.5 * step) < 0.004) at_ends = std::max(at_ends, depth);
  }
  EXPECT_NEAR(at_deepest, 0.0, 0.01);
  EXPECT_LT(at_ends, 0.1 * deepest);
  std::cout << "[ vanderpol ] extension modulation: deepest " << deepest << " rad of |R| "
            << std::fabs(ext->amplitude_rad) << " rad (" << deepest / std::fabs(ext->amplitude_rad)
            << ")\n";
}

INSTANTIATE_TEST_SUITE_P(All, EveryController,
                         ::testing::Values("direct", "kuramoto", "hopf", "vanderpol"));

TEST(Direct, LeggedHoldsMaximumExtensionRollingTheRollingOffset) {
  auto c = make("direct");
  ASSERT_TRUE(c);
  const auto& wheel = paper_robot().wheels[1];
  const auto ext = kin::extension_for_height(wheel.four_bar, wheel.n_arcs, 0.09);
  ASSERT_TRUE(ext);
  const Trace legged = run(*c, DriveCommand{0.1, 0.0, 0.09, WheelMode::legged}, 3.0);
  ASSERT_TRUE(legged.status);
  const auto& t = legged.samples.back().targets;
  EXPECT_NEAR(t.pos_rad[3] - t.pos_rad[2], ext->offset_at_max_extension_rad, 1e-6);
  const Trace rolling = run(*c, DriveCommand{0.1, 0.0, 0.09, WheelMode::rolling}, 3.0);
  ASSERT_TRUE(rolling.status);
  const auto& u = rolling.samples.back().targets;
  EXPECT_NEAR(u.pos_rad[3] - u.pos_rad[2], kin::rolling_offset_rad(wheel.four_bar), 1e-6);
  EXPECT_NEAR(rolling.wheel_rate(1, 1.0), 0.1 / (wheel.four_bar.DA_m + wheel.four_bar.tip_radius_m),
              1e-9);
}

}  // namespace
}  // namespace wheg::test
