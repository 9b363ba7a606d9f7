#pragma once
// Unit quaternions (w, x, y, z), as in BodyPose::q_world_body and PartPose::q_world: the
// one set of rotation helpers for every folder. Plain code for the reason given in
// vec3.hpp: the physics uses these, and its results are compared bit for bit.
//
// Frames: z up; yaw is the turn about z, positive counter-clockwise seen from above.

#include <array>
#include <cmath>

#include <wheg/core/vec3.hpp>

namespace wheg::math {

using Quat = std::array<double, 4>;  // w, x, y, z

// A turn by `angle_rad` about `axis` (any length but zero).
inline Quat quat_axis_angle(const Vec3& axis, double angle_rad) {
  const Vec3 u = normalized(axis);
  const double s = std::sin(0.5 * angle_rad);
  return {std::cos(0.5 * angle_rad), s * u[0], s * u[1], s * u[2]};
}
inline Quat quat_yaw(double yaw_rad) {
  return quat_axis_angle({0.0, 0.0, 1.0}, yaw_rad);
}
// A turn about +y with exact zeros in x and z (quat_axis_angle gives -0 for a negative
// angle, which a JSON writer prints as "-0.0").
inline Quat quat_about_y(double angle_rad) {
  return {std::cos(0.5 * angle_rad), 0.0, std::sin(0.5 * angle_rad), 0.0};
}
// a then b in the body frame: rotate(quat_mul(a, b), v) == rotate(a, rotate(b, v)).
inline Quat quat_mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
// The inverse of a unit quaternion.
inline Quat conjugate(const Quat& q) {
  return {q[0], -q[1], -q[2], -q[3]};
}
// q v q*: a body-frame vector in the outer frame.
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q[1], q[2], q[3]};
  const Vec3 t = scale(2.0, cross(u, v));
  return add(add(v, scale(q[0], t)), cross(u, t));
}
// The rotation taking +z onto `dir` (non-zero) by the shortest arc.
inline Quat quat_z_to(const Vec3& dir) {
  const Vec3 d = normalized(dir);
  const double c = d[2];
  if (c > 1.0 - 1e-12) return {1.0, 0.0, 0.0, 0.0};
  if (c < -1.0 + 1e-12) return {0.0, 1.0, 0.0, 0.0};
  return quat_axis_angle(cross({0.0, 0.0, 1.0}, d), std::acos(c));
}
// Heading [rad] in (-pi, pi]: the yaw of a z-y-x (yaw, pitch, roll) decomposition, the
// direction of the body's x axis projected on the ground.
inline double yaw_rad(const Quat& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

}  // namespace wheg::math
