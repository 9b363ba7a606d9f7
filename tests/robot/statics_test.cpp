#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <wheg/robot/gearing.hpp>
#include <wheg/robot/statics.hpp>

namespace wheg::kin {
namespace {

constexpr double kPi = std::numbers::pi;

FourBar table_v() {
  auto robot = default_robot_description();
  EXPECT_TRUE(robot.ok());
  return robot->wheels[0].four_bar;
}

double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}

// Tips across the working range (kept 1 mm clear of the dead point, where the tension
// grows without bound) and around the wheel, with forces of all directions.
struct Case {
  Vec2 tip_m;
  Vec2 force_n;
};
std::vector<Case> cases(const FourBar& fb) {
  const auto w = working_range(fb);
  std::vector<Case> out;
  for (int i = 0; i <= 8; ++i) {
    const double reach = w.reach_min_m + 0.001 + (w.reach_max_m - w.reach_min_m - 0.002) * i / 8;
    for (double a : {-kPi / 2, -kPi / 2 + 0.5, 0.3, 2.5}) {
      for (Vec2 f : {Vec2{0.0, 20.0}, Vec2{-7.0, 3.0}, Vec2{15.0, -40.0}}) {
        out.push_back({{reach * std::cos(a), reach * std::sin(a)}, f});
      }
    }
  }
  return out;
}

Vec2 tip_at(const FourBar& fb, double outer, double inner) {
  auto j = arc_fk(fb, HubAngles{outer, inner});
  EXPECT_TRUE(j.ok());
  return j->P;
}

// F . dP/dq by central differences with one Richardson step (error O(d^4)): near the dead
// point P(q) curves sharply and a plain difference is not accurate enough.
template <typename TipOf>
double virtual_work_rate(const TipOf& tip_of, double q, Vec2 force) {
  auto central = [&](double d) {
    const Vec2 plus = tip_of(q + d);
    const Vec2 minus = tip_of(q - d);
    return (force.x * (plus.x - minus.x) + force.y * (plus.y - minus.y)) / (2 * d);
  };
  constexpr double d = 1e-7;  // 1 mm from the dead point the offset is only 1e-4 rad from its end
  return (4.0 * central(0.5 * d) - central(d)) / 3.0;
}

TEST(Statics, HubTorquesAddUpToTheMomentAboutTheCentre) {
  const FourBar fb = table_v();
  for (const auto& c : cases(fb)) {
    auto t = hub_torques(fb, c.tip_m, c.force_n);
    ASSERT_TRUE(t.ok()) << t.error().describe();
    EXPECT_NEAR(t->outer_nm + t->inner_nm, cross(c.tip_m, c.force_n), 1e-12);
  }
}

TEST(Statics, HubTorquesAreTheVirtualWorkOfTheTipForce) {
  // tau_j = -dE/dphi_j with E = -F . P(phi_O, phi_I): each hub moved alone, by finite
  // differences of the forward kinematics. Independent of the moment balance.
  const FourBar fb = table_v();
  for (const auto& c : cases(fb)) {
    auto hubs = arc_ik(fb, c.tip_m);
    ASSERT_TRUE(hubs.ok());
    auto t = hub_torques(fb, c.tip_m, c.force_n);
    ASSERT_TRUE(t.ok());
    const double o = hubs->outer_rad;
    const double i = hubs->inner_rad;
    const double q_outer =
        virtual_work_rate([&](double q) { return tip_at(fb, q, i); }, o, c.force_n);
    const double q_inner =
        virtual_work_rate([&](double q) { return tip_at(fb, o, q); }, i, c.force_n);
    const double tol = 1e-7 * (std::fabs(q_outer) + std::fabs(q_inner)) + 1e-9;
    EXPECT_NEAR(t->outer_nm, q_outer, tol);
    EXPECT_NEAR(t->inner_nm, q_inner, tol);
  }
}

TEST(Statics, LinkTensionBalancesTheInnerHub) {
  // The link is a two-force member: the inner-hub torque is its tension times the lever
  // of B - C about D, whatever the sign of the load.
  const FourBar fb = table_v();
  for (const auto& c : cases(fb)) {
    auto t = hub_torques(fb, c.tip_m, c.force_n);
    auto j = arc_fk(fb, *arc_ik(fb, c.tip_m));
    ASSERT_TRUE(t.ok() && j.ok());
    const Vec2 cb{j->B.x - j->C.x, j->B.y - j->C.y};
    const double len = std::hypot(cb.x, cb.y);
    EXPECT_NEAR(t->inner_nm, t->link_tension_n * cross(j->C, cb) / len, 1e-12);
  }
}

TEST(Statics, PlanetarySplitKeepsTheTotalAndMatchesVirtualWork) {
  const FourBar fb = table_v();
  Planetary p;
  p.present = true;
  for (const auto& c : cases(fb)) {
    auto t = hub_torques(fb, c.tip_m, c.force_n);
    ASSERT_TRUE(t.ok());
    const HubTorques s = through_planetary(*t, p);
    EXPECT_NEAR(s.outer_nm + s.inner_nm, t->outer_nm + t->inner_nm, 1e-12);
    EXPECT_NEAR(s.inner_nm, t->inner_nm * 24.0 / 106.0, 1e-12);
    EXPECT_DOUBLE_EQ(s.link_tension_n, t->link_tension_n);
    // Shaft coordinates: the outer shaft carries the ring, the sun shaft drives the carrier.
    auto hubs = arc_ik(fb, c.tip_m);
    const double o = hubs->outer_rad;
    const double sun = inner_shaft_from_hubs(p, o, hubs->inner_rad);
    auto tip = [&](double outer, double sun_rad) {
      return tip_at(fb, outer, inner_hub_from_shafts(p, outer, sun_rad));
    };
    const double q_outer = virtual_work_rate([&](double q) { return tip(q, sun); }, o, c.force_n);
    const double q_sun = virtual_work_rate([&](double q) { return tip(o, q); }, sun, c.force_n);
    const double tol = 1e-7 * (std::fabs(q_outer) + std::fabs(q_sun)) + 1e-9;
    EXPECT_NEAR(s.outer_nm, q_outer, tol);
    EXPECT_NEAR(s.inner_nm, q_sun, tol);
  }
  Planetary none;
  none.present = false;
  const HubTorques t{1.5, -0.25, 3.0};
  const HubTorques same = through_planetary(t, none);
  EXPECT_EQ(same.outer_nm, t.outer_nm);
  EXPECT_EQ(same.inner_nm, t.inner_nm);
}

TEST(Statics, RadialLoadOnAStraightDownTipNeedsNoNetTorque) {
  // A vertical ground reaction on a tip straight below has no moment about D: the hub
  // torques cancel, and the inner one is not zero (the linkage carries the load).
  const FourBar fb = table_v();
  auto t = hub_torques(fb, Vec2{0.0, -0.092}, Vec2{0.0, 40.0});
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->outer_nm + t->inner_nm, 0.0, 1e-12);
  EXPECT_GT(std::fabs(t->inner_nm), 0.01);
}

TEST(Statics, UnreachableTipsAndTheDeadPointAreRefused) {
  const FourBar fb = table_v();
  EXPECT_FALSE(hub_torques(fb, Vec2{0.0, -0.2}, Vec2{0.0, 10.0}).ok());
  EXPECT_FALSE(hub_torques(fb, Vec2{0.0, -0.01}, Vec2{0.0, 10.0}).ok());
  const auto w = working_range(fb);
  auto dead = hub_torques(fb, Vec2{0.0, -w.reach_min_m}, Vec2{0.0, 10.0});
  if (dead.ok()) {
    // Rounding may leave a hair of lever: then the tension must at least be enormous.
    EXPECT_GT(std::fabs(dead->link_tension_n), 1e6);
  }
}

}  // namespace
}  // namespace wheg::kin
