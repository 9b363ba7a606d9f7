#include <cstring>
#include <thread>

#include "engine_test_util.hpp"

namespace wheg::engine::test {
namespace {

struct Trace {
  std::vector<double> values;  // every pose sample, the final hubs and every part pose
};

Trace run(const std::string& scene_name, Fidelity fidelity, double duration_s) {
  DriveSpec spec;
  spec.fidelity = fidelity;
  spec.duration_s = duration_s;
  spec.command = {0.2, 0.3, 0.1, WheelMode::legged};  // a turn: every wheel differs
  const auto r = drive(scene(scene_name), spec);
  EXPECT_TRUE(r.status.ok()) << r.status.error().describe();
  Trace t;
  for (const auto& p : r.poses) {
    t.values.push_back(p.t_s);
    t.values.insert(t.values.end(), p.pose.p_world_body_m.begin(), p.pose.p_world_body_m.end());
    t.values.insert(t.values.end(), p.pose.q_world_body.begin(), p.pose.q_world_body.end());
  }
  for (const auto& h : r.hubs) {
    t.values.push_back(h.pos_rad);
    t.values.push_back(h.vel_rad_s);
  }
  return t;
}

bool bit_identical(const Trace& a, const Trace& b) {
  return a.values.size() == b.values.size() &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0;
}

class Determinism : public ::testing::TestWithParam<Fidelity> {};

TEST_P(Determinism, TwoRunsAreBitIdentical) {
  const Trace a = run("uniform-2", GetParam(), 2.0);
  const Trace b = run("uniform-2", GetParam(), 2.0);
  ASSERT_GT(a.values.size(), 1000U);
  EXPECT_TRUE(bit_identical(a, b));
}

TEST_P(Determinism, ParallelRunsAreBitIdentical) {
  const Trace serial = run("rocks", GetParam(), 2.0);
  Trace left;
  Trace right;
  std::thread t1([&] { left = run("rocks", GetParam(), 2.0); });
  std::thread t2([&] { right = run("rocks", GetParam(), 2.0); });
  t1.join();
  t2.join();
  EXPECT_TRUE(bit_identical(left, right));
  EXPECT_TRUE(bit_identical(left, serial));
}

INSTANTIATE_TEST_SUITE_P(Engine, Determinism,
                         ::testing::Values(Fidelity::articulated, Fidelity::reduced),
                         [](const auto& p) { return std::string(to_string(p.param)); });

}  // namespace
}  // namespace wheg::engine::test
