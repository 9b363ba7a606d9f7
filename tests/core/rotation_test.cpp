#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <wheg/core/rotation.hpp>
#include <wheg/core/vec3.hpp>

namespace wheg::math {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

TEST(Vec3, ArithmeticAndNormalizedKeepsZero) {
  EXPECT_EQ(add({1, 2, 3}, {4, 5, 6}), (Vec3{5, 7, 9}));
  EXPECT_EQ(sub({1, 2, 3}, {4, 5, 6}), (Vec3{-3, -3, -3}));
  EXPECT_EQ(scale(2.0, {1, -2, 3}), (Vec3{2, -4, 6}));
  EXPECT_EQ(dot({1, 2, 3}, {4, 5, 6}), 32.0);
  EXPECT_EQ(cross({1, 0, 0}, {0, 1, 0}), (Vec3{0, 0, 1}));
  EXPECT_EQ(norm({3, 4, 12}), 13.0);
  expect_near(normalized({0, 3, 4}), {0, 0.6, 0.8}, 1e-15);
  EXPECT_EQ(normalized({0, 0, 0}), (Vec3{0, 0, 0}));
}

TEST(Rotation, YawOfAYawTurnIsTheAngleOverTheWholeCircle) {
  for (int i = -179; i <= 180; ++i) {
    const double yaw = i * kPi / 180.0;
    EXPECT_NEAR(yaw_rad(quat_yaw(yaw)), yaw, 1e-12) << i << " deg";
  }
  // Unit quaternions q and -q are the same rotation.
  const Quat q = quat_yaw(2.0);
  EXPECT_NEAR(yaw_rad({-q[0], -q[1], -q[2], -q[3]}), 2.0, 1e-12);
}

TEST(Rotation, YawIsTheHeadingOfTheBodyXAxisWhenPitchedAndRolled) {
  const Quat q = quat_mul(
      quat_yaw(0.7), quat_mul(quat_axis_angle({0, 1, 0}, 0.4), quat_axis_angle({1, 0, 0}, -0.3)));
  const Vec3 x = rotate(q, {1, 0, 0});
  EXPECT_NEAR(yaw_rad(q), std::atan2(x[1], x[0]), 1e-12);
  EXPECT_NEAR(yaw_rad(q), 0.7, 1e-12);
}

TEST(Rotation, RotateTurnsCounterClockwiseAboutTheAxis) {
  expect_near(rotate(quat_yaw(0.5 * kPi), {1, 0, 0}), {0, 1, 0}, 1e-15);
  expect_near(rotate(quat_axis_angle({1, 0, 0}, 0.5 * kPi), {0, 1, 0}), {0, 0, 1}, 1e-15);
  expect_near(rotate(quat_axis_angle({0, 2, 0}, 0.5 * kPi), {0, 0, 1}), {1, 0, 0}, 1e-15);
  // Any length of axis.
  const Vec3 v{0.3, -1.2, 2.0};
  const Quat q = quat_axis_angle({1, 2, 3}, 1.1);
  EXPECT_NEAR(norm(rotate(q, v)), norm(v), 1e-14);
  EXPECT_NEAR(norm(Vec3{q[1], q[2], q[3]}) * norm(Vec3{q[1], q[2], q[3]}) + q[0] * q[0], 1.0,
              1e-15);
}

TEST(Rotation, ProductComposesAndConjugateInverts) {
  const Quat a = quat_axis_angle({1, 2, 3}, 0.8);
  const Quat b = quat_axis_angle({-2, 0.5, 1}, -1.7);
  const Vec3 v{0.4, -0.9, 1.3};
  expect_near(rotate(quat_mul(a, b), v), rotate(a, rotate(b, v)), 1e-14);
  expect_near(rotate(conjugate(a), rotate(a, v)), v, 1e-14);
  const Quat one = quat_mul(a, conjugate(a));
  EXPECT_NEAR(one[0], 1.0, 1e-15);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(one[i], 0.0, 1e-15);
}

TEST(Rotation, AboutYMatchesTheAxisAngleWithExactZeros) {
  for (double angle : {-2.5, -0.3, 0.0, 1.0, 3.0}) {
    const Quat a = quat_about_y(angle);
    const Quat b = quat_axis_angle({0, 1, 0}, angle);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], b[i], 1e-16);
    EXPECT_FALSE(std::signbit(a[1]));
    EXPECT_FALSE(std::signbit(a[3]));
  }
}

TEST(Rotation, ZToTakesZOntoTheDirectionIncludingBothPoles) {
  for (const Vec3& d :
       {Vec3{1, 0, 0}, Vec3{0.3, -0.2, 0.9}, Vec3{-1, 2, -3}, Vec3{0, 0, 5}, Vec3{0, 0, -2}}) {
    expect_near(rotate(quat_z_to(d), {0, 0, 1}), normalized(d), 1e-12);
  }
  EXPECT_EQ(quat_z_to({0, 0, 1}), (Quat{1, 0, 0, 0}));
}

}  // namespace
}  // namespace wheg::math
