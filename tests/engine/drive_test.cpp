#include <cmath>
#include <numbers>

#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>

#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

TEST(Drive, ArticulatedDrivesStraightOnFlatGround) {
  DriveSpec spec;
  spec.duration_s = 4.0;
  const auto r = drive(scene("flat"), spec);
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  // Fixed spokes at 10 cm below the tip: the centre dips between tips, as the paper's
  // direct-drive baseline did; the rolling radius is below h, so v is below the command.
  EXPECT_GT(r.stats.height_mean_m, 0.085);
  EXPECT_LT(r.stats.height_mean_m, 0.100);
  EXPECT_GT(r.stats.height_sd_m, 0.002);
  EXPECT_GT(r.stats.speed_mean_m_s, 0.12);
  EXPECT_LT(r.stats.speed_mean_m_s, 0.16);
  EXPECT_LT(std::fabs(r.stats.lateral_m), 0.005);
  EXPECT_LT(r.loop_error_max_m, 1e-4);
}

TEST(Drive, RollingModeIsARoundWheel) {
  DriveSpec spec;
  spec.command = {0.2, 0.0, 0.073, WheelMode::rolling};
  spec.duration_s = 3.0;
  const auto r = drive(scene("flat"), spec);
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  const FourBar fb = paper_robot().wheels[0].four_bar;
  // Collapsed arcs are the rim: the centre rides at DA + tip radius, nearly constant.
  EXPECT_NEAR(r.stats.height_mean_m, fb.DA_m + fb.tip_radius_m, 0.002);
  EXPECT_LT(r.stats.height_sd_m, 0.0015);
  EXPECT_NEAR(r.stats.speed_mean_m_s, 0.2, 0.02);
}

TEST(Drive, PositiveYawRateTurnsLeft) {
  DriveSpec spec;
  spec.command = {0.1, 0.6, 0.1, WheelMode::legged};
  spec.duration_s = 3.0;
  const auto r = drive(scene("flat"), spec);
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  EXPECT_GT(yaw_of(r.final_pose), 0.3);
  EXPECT_GT(r.final_pose.p_world_body_m[1], 0.0);
}

TEST(Drive, ReducedDrivesToo) {
  DriveSpec spec;
  spec.fidelity = Fidelity::reduced;
  const auto r = drive(scene("flat"), spec);
  ASSERT_TRUE(r.status.ok()) << r.status.error().describe();
  EXPECT_GT(r.stats.speed_mean_m_s, 0.12);
  EXPECT_EQ(r.loop_error_max_m, 0.0);
}

// A controller that sweeps the offset through most of the legged range while the wheels
// turn: every arc and link moves relative to the hubs.
class SweepDrive final : public Controller {
 public:
  explicit SweepDrive(const RobotDescription& robot) : robot_(robot) {}
  std::string_view name() const override { return "sweep"; }
  Status reset(std::uint64_t, const RobotState& state) override {
    for (std::size_t w = 0; w < kWheelCount; ++w) phase_[w] = state.hubs[outer_hub(w)].pos_rad;
    return {};
  }
  Status update(const ControllerInput& in, HubTargets& out) override {
    const FourBar& fb = robot_.wheels[0].four_bar;
    const auto lo = kin::extension_for_height(fb, 5, 0.105);
    const auto hi = kin::extension_for_height(fb, 5, 0.08);
    t_ += in.dt_s;
    const double mid = 0.5 * (lo->offset_below_rad + hi->offset_below_rad);
    const double amp = 0.5 * (hi->offset_below_rad - lo->offset_below_rad);
    const double offset = mid + amp * std::sin(2.0 * std::numbers::pi * 1.5 * t_);
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      phase_[w] += 2.5 * in.dt_s;
      out.pos_rad[outer_hub(w)] = phase_[w];
      out.pos_rad[inner_hub(w)] = phase_[w] + offset;
      out.vel_rad_s[outer_hub(w)] = 2.5;
      out.vel_rad_s[inner_hub(w)] = 2.5;
    }
    return {};
  }
  std::span<const std::string> state_names() const override { return {}; }
  std::span<const double> state_values() const override { return {}; }

 private:
  RobotDescription robot_;
  std::array<double, kWheelCount> phase_{};
  double t_ = 0.0;
};

TEST(Drive, FourBarLoopStaysClosedWhileDrivingAndExtending) {
  const RobotDescription robot = paper_robot();
  Scene sc = scene("uniform-2");
  sc.start.height_m = 0.095;
  SimBackend backend(robot, sc, {});
  SweepDrive controller(robot);
  ControlLoop loop(backend, controller, 0.02);
  ASSERT_TRUE(loop.start(1).ok());
  double worst = 0.0;
  double e_lo = 10.0;
  double e_hi = -10.0;
  for (int tick = 0; tick < 150; ++tick) {
    RobotState state;
    ASSERT_TRUE(backend.read(state).ok());
    ControllerInput in{0.02, {}, state};
    HubTargets targets;
    ASSERT_TRUE(controller.update(in, targets).ok());
    ASSERT_TRUE(backend.write(targets).ok());
    for (int k = 0; k < 20; ++k) {  // every physics step, not only at the ticks
      auto s = backend.advance(0.001);
      ASSERT_TRUE(s.ok()) << s.error().describe();
      worst = std::max(worst, backend.world()->loop_error_m());
    }
    const double e = backend.world()->hubs()[1].pos_rad - backend.world()->hubs()[0].pos_rad;
    e_lo = std::min(e_lo, e);
    e_hi = std::max(e_hi, e);
  }
  std::printf("loop error max %.3g mm, offset swept [%.3f, %.3f] rad\n", 1e3 * worst, e_lo, e_hi);
  EXPECT_GT(e_hi - e_lo, 0.2);  // the linkage did move
  EXPECT_LT(worst, 1e-4);       // < 0.1 mm
  EXPECT_GT(backend.world()->chassis_pose().p_world_body_m[0], 0.2);
}

TEST(Sensors, AtRestTheyReadTheWeight) {
  for (Fidelity f : {Fidelity::articulated, Fidelity::reduced}) {
    DriveSpec spec;
    spec.fidelity = f;
    spec.command.v_m_s = 0.0;
    spec.duration_s = 0.5;
    const RobotDescription robot = paper_robot();
    SimOptions options;
    options.world.fidelity = f;
    Scene sc = scene("flat");
    sc.start.height_m = 0.1;
    SimBackend backend(robot, sc, options);
    ConstantDrive controller(robot);
    ControlLoop loop(backend, controller, 0.02);
    ASSERT_TRUE(loop.start(1).ok());
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(loop.tick({0.0, 0.0, 0.1, WheelMode::legged}).ok());
    const World& w = *backend.world();
    double normal = 0.0;
    int touching = 0;
    for (const auto& a : w.arc_contacts()) {
      normal += a.normal_n;
      touching += a.contacts > 0 ? 1 : 0;
    }
    EXPECT_NEAR(normal, robot.total_mass_kg() * 9.81, 0.02 * robot.total_mass_kg() * 9.81)
        << to_string(f);
    EXPECT_GE(touching, 4);
    EXPECT_NEAR(w.imu().accel_body_m_s2[2], 9.81, 0.05);
    EXPECT_NEAR(w.imu().gyro_body_rad_s[1], 0.0, 1e-3);
    // Motion capture at 100 Hz.
    const auto& trace = backend.pose_trace();
    ASSERT_GT(trace.size(), 10U);
    EXPECT_NEAR(trace[5].t_s - trace[4].t_s, 0.01, 1e-9);
    RobotState state;
    ASSERT_TRUE(backend.read(state).ok());
    EXPECT_TRUE(state.has_body_pose);
    EXPECT_EQ(state.body_pose, trace.back().pose);
  }
}

TEST(Parts, BothFidelitiesDescribeTheSameParts) {
  const RobotDescription robot = paper_robot();
  Scene sc = scene("flat");
  sc.start.height_m = 0.1;
  WorldOptions a;
  WorldOptions r;
  r.fidelity = Fidelity::reduced;
  auto wa = World::create(robot, sc, a);
  auto wr = World::create(robot, sc, r);
  ASSERT_TRUE(wa.ok() && wr.ok());
  const auto& pa = (*wa)->parts();
  const auto& pr = (*wr)->parts();
  ASSERT_EQ(pa.size(), 1U + kWheelCount * (2U + 5U));
  ASSERT_EQ(pr.size(), pa.size());
  std::vector<Pose> qa;
  std::vector<Pose> qr;
  (*wa)->part_poses(qa);
  (*wr)->part_poses(qr);
  ASSERT_EQ(qa.size(), pa.size());
  ASSERT_EQ(qr.size(), pa.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].name, pr[i].name);
    EXPECT_EQ(pa[i].shapes.size(), pr[i].shapes.size());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(qa[i].p_m[k], qr[i].p_m[k], 1e-9) << pa[i].name;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(qa[i].q[k], qr[i].q[k], 1e-9) << pa[i].name;
  }
  EXPECT_EQ(pa[0].name, "chassis");
  EXPECT_EQ(pa[1].name, "wheel0.outer_hub");
  EXPECT_EQ(pa[3].name, "wheel0.arc0");
  EXPECT_EQ(pa.back().name, "wheel3.arc4");
}

}  // namespace
}  // namespace wheg::engine::test
