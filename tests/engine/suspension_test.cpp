// The sprung sliders of a robot description (docs/robots.md, `suspension`) in both
// fidelities and both axle models, with the authors' Webots robot (wheg5-webots).

#include <cstdio>

#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

RobotDescription webots_robot() {
  auto r = load_robot_description(kAssets / "robots" / "wheg5-webots.json");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  return r.ok() ? *r : RobotDescription{};
}

struct Probe {
  Status status;
  std::array<double, kWheelCount> travel_max_m{};  // over the driven part
  std::array<double, kWheelCount> travel_min_m{1.0, 1.0, 1.0, 1.0};
  std::array<double, kWheelCount> travel_hold_m{};  // at the end of the hold
  std::array<double, kWheelCount> travel_end_m{};
  double z_mean_m = 0.0;  // chassis, over the driven part
  double x_start_m = 0.0;
  double x_end_m = 0.0;
  double duration_s = 0.0;
  bool chassis_touched = false;
  std::array<HubState, kHubCount> hubs{};
};

struct ProbeSpec {
  Fidelity fidelity = Fidelity::articulated;
  AxleModel axle = AxleModel::automatic;
  DriveCommand command{0.05, 0.0, 0.10, WheelMode::legged};
  double settle_s = 1.0;
  double duration_s = 2.0;
  bool verbose = false;
};

Probe probe(const RobotDescription& robot, Scene sc, const ProbeSpec& spec) {
  sc.physics.axle = spec.axle;
  if (spec.axle == AxleModel::bushing) {
    // The carriages are light: a softer bushing keeps the explicit springs stable. 1.5e4, not
    // 2e4: since the stability limit moved to omega h = 1.3 (5837648) the world refuses more
    // than 1.94e4 N/m for wheg5-webots at 1 ms.
    sc.physics.axle_stiffness_n_m = 1.5e4;
    sc.physics.axle_tilt_stiffness_nm_rad = 20.0;
    sc.physics.axle_tilt_damping_nm_s_rad = 0.01;
    sc.physics.axle_damping_n_s_m = 10.0;
  }
  SimOptions options;
  options.world.fidelity = spec.fidelity;
  if (spec.command.mode == WheelMode::legged) {
    RobotStart start = sc.start;
    start.height_m = spec.command.h_m;
    options.world.start = start;
  }
  SimBackend backend(robot, sc, options);
  ConstantDrive controller(robot);
  constexpr double kPeriod_s = 0.02;
  ControlLoop loop(backend, controller, kPeriod_s);
  Probe p;
  p.status = loop.start(1);
  if (!p.status) return p;
  DriveCommand hold = spec.command;
  hold.v_m_s = 0.0;
  const auto settle = static_cast<int>(std::lround(spec.settle_s / kPeriod_s));
  const auto ticks = static_cast<int>(std::lround(spec.duration_s / kPeriod_s));
  const World& world = *backend.world();
  for (int i = 0; i < settle + ticks; ++i) {
    p.status = loop.tick(i < settle ? hold : spec.command);
    if (!p.status) return p;
    if (i == settle) {
      p.x_start_m = world.chassis_pose().p_world_body_m[0];
      for (std::size_t w = 0; w < kWheelCount; ++w)
        p.travel_hold_m[w] = world.suspension_travel_m(w);
    }
    if (i >= settle) {
      p.z_mean_m += world.chassis_pose().p_world_body_m[2] / ticks;
      p.chassis_touched = p.chassis_touched || world.chassis_contact();
      for (std::size_t w = 0; w < kWheelCount; ++w) {
        p.travel_max_m[w] = std::max(p.travel_max_m[w], world.suspension_travel_m(w));
        p.travel_min_m[w] = std::min(p.travel_min_m[w], world.suspension_travel_m(w));
      }
    }
    if (spec.verbose && i % 10 == 0) {
      const auto& h = world.hubs();
      std::printf("t %.2f z %.4f x %.4f travel %.4f %.4f %.4f %.4f rate %.3f %.3f\n",
                  world.time_s(), world.chassis_pose().p_world_body_m[2],
                  world.chassis_pose().p_world_body_m[0], world.suspension_travel_m(0),
                  world.suspension_travel_m(1), world.suspension_travel_m(2),
                  world.suspension_travel_m(3), h[0].vel_rad_s, h[1].vel_rad_s);
    }
  }
  for (std::size_t w = 0; w < kWheelCount; ++w) p.travel_end_m[w] = world.suspension_travel_m(w);
  p.x_end_m = world.chassis_pose().p_world_body_m[0];
  p.duration_s = spec.duration_s;
  p.hubs = world.hubs();
  return p;
}

// The Webots robot with springs that hold the chassis between the stops (3000 N/m relaxed
// 15 mm below the bump stop: 24.5 N rests 6.8 mm below it).
RobotDescription sprung_robot(double damping_n_s_m) {
  RobotDescription r = webots_robot();
  for (auto& w : r.wheels) {
    w.suspension->stiffness_n_m = 3000.0;
    w.suspension->neutral_m = 0.015;
    w.suspension->damping_n_s_m = damping_n_s_m;
  }
  return r;
}

struct Case {
  Fidelity fidelity;
  AxleModel axle;
};

class SuspensionModels : public ::testing::TestWithParam<Case> {};

TEST_P(SuspensionModels, WebotsRobotStandsOnItsBumpStopsAndRolls) {
  ProbeSpec spec;
  spec.fidelity = GetParam().fidelity;
  spec.axle = GetParam().axle;
  spec.duration_s = 3.0;
  const Probe p = probe(webots_robot(), scene("flat"), spec);
  ASSERT_TRUE(p.status.ok()) << p.status.error().describe();
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    // 24.5 N on a spring that carries 10 N at the stop: the stop takes the rest.
    EXPECT_NEAR(p.travel_hold_m[w], 0.0, 5e-4) << "wheel " << w;
    EXPECT_GE(p.travel_min_m[w], -5e-4) << "wheel " << w;
    EXPECT_LE(p.travel_max_m[w], 0.02 + 5e-4) << "wheel " << w;
  }
  EXPECT_FALSE(p.chassis_touched);
  // Standing on legs at h 0.1 m: the beam (0.02 m above the wheel centres) well clear.
  EXPECT_GT(p.z_mean_m, 0.08);
  const double speed = (p.x_end_m - p.x_start_m) / p.duration_s;
  EXPECT_NEAR(speed, 0.05, 0.015);
}

TEST_P(SuspensionModels, WebotsRobotRollsWithItsArcsFolded) {
  // Rolling, the inner motors (10 N m, no gearing) press the offset against its stop: the
  // reduced model once let that stalled torque turn the wheels backwards.
  ProbeSpec spec;
  spec.fidelity = GetParam().fidelity;
  spec.axle = GetParam().axle;
  spec.command = {0.05, 0.0, 0.10, WheelMode::rolling};
  spec.duration_s = 3.0;
  const Probe p = probe(webots_robot(), scene("flat"), spec);
  ASSERT_TRUE(p.status.ok()) << p.status.error().describe();
  EXPECT_NEAR((p.x_end_m - p.x_start_m) / p.duration_s, 0.05, 0.01);
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    EXPECT_NEAR(p.travel_hold_m[w], 0.0, 5e-4) << "wheel " << w;
  }
}

TEST_P(SuspensionModels, SoftSpringRestsWhereTheStaticsSay) {
  ProbeSpec spec;
  spec.fidelity = GetParam().fidelity;
  spec.axle = GetParam().axle;
  spec.settle_s = 2.0;  // c / k = 0.067 s
  spec.duration_s = 0.1;
  const RobotDescription robot = sprung_robot(200.0);
  const Probe p = probe(robot, scene("flat"), spec);
  ASSERT_TRUE(p.status.ok()) << p.status.error().describe();
  const SuspensionRest rest =
      suspension_rest(*robot.wheels[0].suspension, suspension_load_n(robot));
  ASSERT_EQ(rest.on, SuspensionRest::On::spring);
  // The springs are linear, so their mean travel carries the chassis' weight whatever the
  // split: the legs' tips and the hub torques load the rear wheels more than the front.
  double mean_m = 0.0;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    mean_m += 0.25 * p.travel_hold_m[w];
    EXPECT_GT(p.travel_hold_m[w], 0.002) << "wheel " << w;
    EXPECT_LT(p.travel_hold_m[w], 0.018) << "wheel " << w;
  }
  EXPECT_NEAR(mean_m, rest.travel_m, 3e-4);
}

INSTANTIATE_TEST_SUITE_P(Engine, SuspensionModels,
                         ::testing::Values(Case{Fidelity::articulated, AxleModel::hinge},
                                           Case{Fidelity::articulated, AxleModel::bushing},
                                           Case{Fidelity::reduced, AxleModel::automatic}),
                         [](const auto& p) {
                           return std::string(to_string(p.param.fidelity)) + "_" +
                                  std::string(to_string(p.param.axle));
                         });

TEST(Suspension, AStepUnderOneWheelPushesItsSliderUp) {
  Scene sc = scene("flat");
  ObstacleSpec step;
  step.kind = ObstacleKind::box;
  step.label = "left-step";
  step.position_m = {0.6, 0.24};  // under the left wheels' path only
  step.size_m = {0.6, 0.12, 0.02};
  sc.obstacles.push_back(step);
  ProbeSpec spec;
  spec.command.v_m_s = 0.1;
  spec.duration_s = 4.0;
  const RobotDescription robot = sprung_robot(200.0);
  const Probe p = probe(robot, sc, spec);
  ASSERT_TRUE(p.status.ok()) << p.status.error().describe();
  // The front-left wheel climbs 2 cm: its slider is pushed up from its rest, and the chassis
  // warps onto the diagonal: the front-right slider extends (8.5 -> 0.6-5 and 12-13 mm).
  EXPECT_GT(p.x_end_m, 0.3);  // the front-left wheel (0.155 m ahead) is on the step
  EXPECT_LT(p.travel_min_m[0], p.travel_hold_m[0] - 0.003);
  EXPECT_GT(p.travel_max_m[1], p.travel_hold_m[1] + 0.002);
}

}  // namespace
}  // namespace wheg::engine::test
