#pragma once
// Small 3-D helpers on plain arrays (engine-internal).

#include <cmath>

#include <wheg/engine/geometry.hpp>

namespace wheg::engine::math {

inline Vec3 add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
inline Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3 scale(double s, const Vec3& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? scale(1.0 / n, a) : Vec3{0.0, 0.0, 0.0};
}

inline Quat quat_axis_angle(const Vec3& axis, double angle_rad) {
  const Vec3 u = normalized(axis);
  const double s = std::sin(0.5 * angle_rad);
  return {std::cos(0.5 * angle_rad), s * u[0], s * u[1], s * u[2]};
}
inline Quat quat_yaw(double yaw_rad) {
  return quat_axis_angle({0.0, 0.0, 1.0}, yaw_rad);
}
inline Quat quat_mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q[1], q[2], q[3]};
  const Vec3 t = scale(2.0, cross(u, v));
  return add(add(v, scale(q[0], t)), cross(u, t));
}
inline Quat conjugate(const Quat& q) {
  return {q[0], -q[1], -q[2], -q[3]};
}
// The rotation taking +z onto `dir` (shortest arc).
inline Quat quat_z_to(const Vec3& dir) {
  const Vec3 d = normalized(dir);
  const double c = d[2];
  if (c > 1.0 - 1e-12) return {1.0, 0.0, 0.0, 0.0};
  if (c < -1.0 + 1e-12) return {0.0, 1.0, 0.0, 0.0};
  return quat_axis_angle(cross({0.0, 0.0, 1.0}, d), std::acos(c));
}

}  // namespace wheg::engine::math
