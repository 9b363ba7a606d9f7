#include <cmath>

#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

class Parity : public ::testing::TestWithParam<const char*> {};

// The reduced model may stand in for the articulated one on large sweeps: on flat ground
// and on uniform-2 its height mean is within 5 mm and its speed within 10 %.
TEST_P(Parity, ReducedMatchesArticulated) {
  DriveSpec spec;
  spec.duration_s = 8.0;
  spec.command = {0.2, 0.0, 0.1, WheelMode::legged};
  const auto a = drive(scene(GetParam()), spec);
  spec.fidelity = Fidelity::reduced;
  const auto r = drive(scene(GetParam()), spec);
  ASSERT_TRUE(a.status.ok()) << a.status.error().describe();
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  std::printf("%s: height %.4f / %.4f m (diff %.2f mm), speed %.4f / %.4f m/s (%.2f %%)\n",
              GetParam(), a.stats.height_mean_m, r.stats.height_mean_m,
              1e3 * (r.stats.height_mean_m - a.stats.height_mean_m), a.stats.speed_mean_m_s,
              r.stats.speed_mean_m_s,
              100.0 * (r.stats.speed_mean_m_s / a.stats.speed_mean_m_s - 1.0));
  EXPECT_LT(std::fabs(r.stats.height_mean_m - a.stats.height_mean_m), 0.005);
  EXPECT_LT(std::fabs(r.stats.speed_mean_m_s / a.stats.speed_mean_m_s - 1.0), 0.10);
}

INSTANTIATE_TEST_SUITE_P(Engine, Parity, ::testing::Values("flat", "uniform-2"), [](const auto& p) {
  std::string n = p.param;
  for (char& ch : n) ch = ch == '-' ? '_' : ch;
  return n;
});

}  // namespace
}  // namespace wheg::engine::test

namespace wheg::engine::test {
namespace {

// The bushing axle (each wheel its own ODE island, the default) against the rigid hinge.
TEST(AxleBushing, MatchesTheRigidHinge) {
  DriveSpec spec;
  spec.duration_s = 4.0;
  spec.command = {0.2, 0.0, 0.1, WheelMode::legged};
  Scene sc = scene("uniform-2");
  sc.physics.axle = AxleModel::hinge;
  const auto hinge = drive(sc, spec);
  sc.physics.axle = AxleModel::bushing;
  const auto bushing = drive(sc, spec);
  ASSERT_TRUE(hinge.status.ok()) << hinge.status.error().describe();
  ASSERT_TRUE(bushing.status.ok()) << bushing.status.error().describe();
  std::printf("hinge %.4f m %.4f m/s, bushing %.4f m %.4f m/s\n", hinge.stats.height_mean_m,
              hinge.stats.speed_mean_m_s, bushing.stats.height_mean_m,
              bushing.stats.speed_mean_m_s);
  EXPECT_LT(std::fabs(bushing.stats.height_mean_m - hinge.stats.height_mean_m), 0.001);
  EXPECT_LT(std::fabs(bushing.stats.speed_mean_m_s / hinge.stats.speed_mean_m_s - 1.0), 0.03);
  EXPECT_LT(bushing.loop_error_max_m, 1e-4);
}

TEST(AxleBushing, TooStiffForTheStepIsRefused) {
  Scene sc = scene("flat");
  sc.physics.axle = AxleModel::bushing;
  sc.physics.axle_stiffness_n_m = 2e6;
  auto w = World::create(paper_robot(), sc, {});
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().field, "physics.axle_stiffness_n_m");
  EXPECT_NE(w.error().message.find("must be <= "), std::string::npos) << w.error().message;
  // The reduced model keeps its hinge: the setting does not apply there.
  WorldOptions reduced;
  reduced.fidelity = Fidelity::reduced;
  EXPECT_TRUE(World::create(paper_robot(), sc, reduced).ok());
}

TEST(AxleAutomatic, TakesTheBushingWhenStableAndTheHingeOtherwise) {
  Scene sc = scene("flat");
  ASSERT_EQ(sc.physics.axle, AxleModel::automatic);
  auto fast = World::create(paper_robot(), sc, {});
  ASSERT_TRUE(fast.ok()) << fast.error().describe();
  EXPECT_EQ((*fast)->scene().physics.axle, AxleModel::bushing);
  // A 10 ms step cannot hold the default bushing stably: the automatic choice falls back to
  // the hinge instead of refusing the scene; asking for the bushing explicitly is refused.
  sc.physics.step_s = 0.01;
  auto coarse = World::create(paper_robot(), sc, {});
  ASSERT_TRUE(coarse.ok()) << coarse.error().describe();
  EXPECT_EQ((*coarse)->scene().physics.axle, AxleModel::hinge);
  sc.physics.axle = AxleModel::bushing;
  EXPECT_FALSE(World::create(paper_robot(), sc, {}).ok());
  // The reduced model always has its hinge.
  sc = scene("flat");
  WorldOptions reduced;
  reduced.fidelity = Fidelity::reduced;
  auto r = World::create(paper_robot(), sc, reduced);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)->scene().physics.axle, AxleModel::hinge);
}

}  // namespace
}  // namespace wheg::engine::test
