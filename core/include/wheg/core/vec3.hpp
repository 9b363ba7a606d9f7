#pragma once
// 3-vector arithmetic on plain arrays, the type every value in core, robot, engine and
// hardware already carries (BodyPose, PartPose, shapes).
//
// Plain code rather than Eigen: these run inside the physics step, and the engine's
// determinism and parity tests compare results bit for bit against runs made with exactly
// these formulas; Eigen's expression evaluation (and its SIMD paths) is free to order the
// arithmetic differently. Converting std::array to Eigen maps at every call would also cost
// more than the few multiplications done here.

#include <array>
#include <cmath>

namespace wheg::math {

using Vec3 = std::array<double, 3>;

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
// The zero vector stays zero.
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? scale(1.0 / n, a) : Vec3{0.0, 0.0, 0.0};
}

}  // namespace wheg::math
