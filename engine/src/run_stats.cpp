#include <cmath>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/run_stats.hpp>

namespace wheg::engine {

RunStats run_stats(const std::vector<PoseSample>& samples, const StaticGeometry& ground,
                   double wheel_centre_above_com_m, double from_s) {
  RunStats s;
  const PoseSample* first = nullptr;
  const PoseSample* last = nullptr;
  double sum = 0.0;
  double sum2 = 0.0;
  for (const auto& p : samples) {
    if (p.t_s < from_s) continue;
    if (first == nullptr) first = &p;
    last = &p;
    const auto& pos = p.pose.p_world_body_m;
    const Vec3 up = math::rotate(p.pose.q_world_body, {0.0, 0.0, wheel_centre_above_com_m});
    const double h = pos[2] + up[2] - ground.ground_height_at(pos[0], pos[1]);
    sum += h;
    sum2 += h * h;
    ++s.samples;
  }
  if (s.samples == 0) return s;
  const double n = static_cast<double>(s.samples);
  s.height_mean_m = sum / n;
  s.height_sd_m = std::sqrt(std::fmax(0.0, sum2 / n - s.height_mean_m * s.height_mean_m));
  s.duration_s = last->t_s - first->t_s;
  const Vec3 heading = math::rotate(first->pose.q_world_body, {1.0, 0.0, 0.0});
  const Vec3 left = math::rotate(first->pose.q_world_body, {0.0, 1.0, 0.0});
  const Vec3 d = math::sub(last->pose.p_world_body_m, first->pose.p_world_body_m);
  const double along = d[0] * heading[0] + d[1] * heading[1];
  s.speed_mean_m_s = s.duration_s > 0.0 ? along / s.duration_s : 0.0;
  s.lateral_m = d[0] * left[0] + d[1] * left[1];
  s.final_pose.p_m = last->pose.p_world_body_m;
  s.final_pose.q = last->pose.q_world_body;
  return s;
}

}  // namespace wheg::engine
