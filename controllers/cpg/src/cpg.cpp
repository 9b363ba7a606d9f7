#include <algorithm>
#include <cmath>
#include <limits>

#include <wheg/cpg/cpg.hpp>

namespace wheg::cpg {

double wrap_sym(double x, double period) {
  return x - period * std::floor(x / period + 0.5);
}

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

std::array<double, kWheels> random_phases(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::array<double, kWheels> phases{};
  for (auto& p : phases) p = kTwoPi * uniform01(rng);
  return phases;
}

int substeps(double dt_s, double max_step_s, double fastest_rate_rad_s) {
  const double by_step = dt_s / max_step_s;
  const double by_phase = std::abs(fastest_rate_rad_s) * dt_s / 0.5;
  const double n = std::ceil(std::max({1.0, by_step, by_phase}) - 1e-9);
  return static_cast<int>(std::min(n, 10000.0));
}

void check_robot(const wheg_robot_facts& robot) {
  if (robot.struct_size < sizeof(wheg_robot_facts)) {
    throw plugin::PluginError(WHEG_ERR_BAD_ROBOT, "robot facts from an older host");
  }
  for (std::size_t i = 0; i < kWheels; ++i) {
    if (robot.n_arcs[i] < 2) {
      throw plugin::PluginError(WHEG_ERR_BAD_ROBOT,
                                "wheel " + std::to_string(i) + ": n_arcs must be >= 2");
    }
    if (!(robot.rolling_radius_m[i] > 0.0)) {
      throw plugin::PluginError(WHEG_ERR_BAD_ROBOT,
                                "wheel " + std::to_string(i) + ": rolling radius must be > 0");
    }
  }
  if (!(robot.half_track_m > 0.0)) {
    throw plugin::PluginError(WHEG_ERR_BAD_ROBOT, "half track width must be > 0");
  }
  if (!(robot.height_min_m > 0.0 && robot.height_max_m > robot.height_min_m)) {
    throw plugin::PluginError(WHEG_ERR_BAD_ROBOT, "empty height range");
  }
  if (robot.extension_for_height == nullptr) {
    throw plugin::PluginError(WHEG_ERR_BAD_ROBOT, "no kinematics callback");
  }
}

CommandMap::CommandMap(const wheg_robot_facts& robot) : robot_(&robot) {}

int CommandMap::update(const wheg_controller_input& in, plugin::Message& msg) {
  if (!(std::isfinite(in.dt_s) && in.dt_s > 0.0 && in.dt_s <= 1.0)) {
    return msg.fail(WHEG_ERR_BAD_INPUT, "dt_s = %g s: must be in (0, 1] s", in.dt_s);
  }
  if (!std::isfinite(in.v_m_s) || !std::isfinite(in.w_rad_s) || !std::isfinite(in.h_m)) {
    return msg.fail(WHEG_ERR_BAD_COMMAND, "command is not finite (v %g m/s, w %g rad/s, h %g m)",
                    in.v_m_s, in.w_rad_s, in.h_m);
  }
  if (in.mode != WHEG_MODE_ROLLING && in.mode != WHEG_MODE_LEGGED) {
    return msg.fail(WHEG_ERR_BAD_COMMAND, "unknown wheel mode %d (0 rolling, 1 legged)",
                    static_cast<int>(in.mode));
  }
  if (!(in.h_m == cached_h_m_)) {
    if (!(in.h_m >= robot_->height_min_m && in.h_m <= robot_->height_max_m)) {
      return msg.fail(WHEG_ERR_BAD_COMMAND,
                      "h_m = %.4f m is outside the valid height range [%.4f, %.4f] m", in.h_m,
                      robot_->height_min_m, robot_->height_max_m);
    }
    std::array<wheg_extension, kWheels> ext{};
    for (std::size_t i = 0; i < kWheels; ++i) {
      const int rc = robot_->extension_for_height(robot_->extension_context, static_cast<int>(i),
                                                  in.h_m, &ext[i], msg.buffer(), msg.size());
      if (rc != WHEG_OK) return rc;
    }
    extension_ = ext;
    cached_h_m_ = in.h_m;
  }
  const bool legged = in.mode == WHEG_MODE_LEGGED;
  const double turn_m_s = in.w_rad_s * robot_->half_track_m;
  for (std::size_t i = 0; i < kWheels; ++i) {
    auto& t = targets_[i];
    t.height_m = legged ? in.h_m : robot_->rolling_radius_m[i];
    // facts 3.7: the +/- is on the turning term; the left side is slower for w > 0.
    const double speed_m_s = side(i) == 0 ? in.v_m_s - turn_m_s : in.v_m_s + turn_m_s;
    t.wheel_rate_rad_s = speed_m_s / t.height_m;
    t.omega_star_rad_s = 0.5 * robot_->n_arcs[i] * t.wheel_rate_rad_s;
    t.ext_offset_rad =
        legged ? extension_[i].offset_max_extension_rad : robot_->rolling_offset_rad[i];
    t.ext_amplitude_rad = legged ? extension_[i].amplitude_rad : 0.0;
    t.outer_below_rad = extension_[i].outer_below_rad;
  }
  return WHEG_OK;
}

}  // namespace wheg::cpg
