#pragma once
// Pieces shared by the built-in controller plugins: the fixed-step integrator, the
// command -> per-wheel targets map (eq. 7 with facts.md 3.7, X and R from the host's
// kinematics), the critically damped tracking filters of eq. 5, and seeded phases.
// Everything here is allocation-free and exception-free on the update path.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

#include <wheg/controller_plugin.hpp>

namespace wheg::cpg {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr std::size_t kWheels = WHEG_WHEEL_COUNT;

constexpr std::size_t outer_hub(std::size_t wheel) {
  return 2 * wheel;
}
constexpr std::size_t inner_hub(std::size_t wheel) {
  return 2 * wheel + 1;
}
// 0 for the left side (even wheels), 1 for the right.
constexpr int side(std::size_t wheel) {
  return static_cast<int>(wheel % 2);
}

// x reduced to [-period/2, period/2).
double wrap_sym(double x, double period);
// x reduced to [0, period).
double wrap_pos(double x, double period);

// The representative of `target` (mod period) nearest to `current`: a new alignment never
// makes a wheel catch up a whole step.
inline double nearest_representative(double target, double current, double period) {
  return current + wrap_sym(target - current, period);
}

// Uniform in [0, 1) from the top 53 bits of the generator: the same sequence on every
// standard library (std::uniform_real_distribution is implementation-defined).
double uniform01(std::mt19937_64& rng);

// Four initial oscillator phases in [0, 2 pi) drawn from `seed`.
std::array<double, kWheels> random_phases(std::uint64_t seed);

// Classic fixed-step Runge-Kutta 4 on a fixed-size state; f(y, dydt). No allocation.
template <std::size_t N, class F>
void rk4_step(std::array<double, N>& y, double h, F&& f) {
  std::array<double, N> k1, k2, k3, k4, tmp;
  f(y, k1);
  for (std::size_t i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
  f(tmp, k2);
  for (std::size_t i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
  f(tmp, k3);
  for (std::size_t i = 0; i < N; ++i) tmp[i] = y[i] + h * k3[i];
  f(tmp, k4);
  for (std::size_t i = 0; i < N; ++i) {
    y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

// Substeps for one tick: each at most max_step_s long and turning a phase running at
// `fastest_rate_rad_s` by at most 0.5 rad (phase unwrapping needs less than pi).
int substeps(double dt_s, double max_step_s, double fastest_rate_rad_s);

// Eq. 5's amplitude/offset dynamics, x'' = a (a/4 (target - x) - x'): critically damped,
// natural frequency a/2, no overshoot. Also used to blend mode and height changes.
inline double critical_accel(double gain_1_s, double target, double x, double x_dot) {
  return gain_1_s * (0.25 * gain_1_s * (target - x) - x_dot);
}

// What one wheel should do for the current command.
struct WheelTarget {
  double height_m = 0.0;           // h (legged) or the collapsed wheel's rolling radius
  double wheel_rate_rad_s = 0.0;   // differential drive, (v -/+ w L1) / height
  double omega_star_rad_s = 0.0;   // eq. 7 (facts 3.7): (N_a / 2) wheel_rate
  double ext_offset_rad = 0.0;     // X (legged) or the rolling offset
  double ext_amplitude_rad = 0.0;  // R = X - offset_below (legged) or 0
  double outer_below_rad = 0.0;    // outer hub angle with a tip straight below, mod 2 pi / N
};

// Checks the tick's input and maps the command to per-wheel targets. Calls the host's
// kinematics only when h changes.
class CommandMap {
 public:
  explicit CommandMap(const wheg_robot_facts& robot);

  // WHEG_OK, or an error code with the reason in msg (dt, non-finite command, unknown
  // mode, h outside the valid range: checked in both modes, it is the height the wheels
  // open to).
  int update(const wheg_controller_input& input, plugin::Message& msg);

  const WheelTarget& wheel(std::size_t i) const { return targets_[i]; }
  const wheg_robot_facts& robot() const { return *robot_; }
  double step_angle_rad(std::size_t i) const { return kTwoPi / robot_->n_arcs[i]; }
  // theta = (2 / N_a) phi: one oscillator cycle is two steps of the wheel.
  double theta_per_phase(std::size_t i) const { return 2.0 / robot_->n_arcs[i]; }
  // Forces the next update to ask the kinematics again (after reset).
  void invalidate() { cached_h_m_ = std::nan(""); }

 private:
  const wheg_robot_facts* robot_;
  double cached_h_m_ = std::nan("");
  std::array<wheg_extension, kWheels> extension_{};
  std::array<WheelTarget, kWheels> targets_{};
};

// Validates the robot facts for the built-ins: four wheels with n_arcs >= 2, positive
// half track, a non-empty height range, a kinematics callback. Throws PluginError.
void check_robot(const wheg_robot_facts& robot);

// Gains and targets shared by the CPG plugins' shape filters: per wheel the extension
// amplitude r (target R), the extension offset x (target X) and the alignment c of
// theta = (2/N) phi + c (target: tip straight below at minimum extension, facts 3.10;
// starts where the measured hub is, so the first target does not jump).
struct ShapeGains {
  double a_r_1_s = 20.0;
  double a_x_1_s = 20.0;
  double a_align_1_s = 4.0;
};

// Offsets inside a state vector of the 24 shape-filter states starting at `base`.
struct ShapeLayout {
  std::size_t base = 0;
  std::size_t r(std::size_t i) const { return base + i; }
  std::size_t r_dot(std::size_t i) const { return base + 4 + i; }
  std::size_t x(std::size_t i) const { return base + 8 + i; }
  std::size_t x_dot(std::size_t i) const { return base + 12 + i; }
  std::size_t c(std::size_t i) const { return base + 16 + i; }
  std::size_t c_dot(std::size_t i) const { return base + 20 + i; }
  static constexpr std::size_t kSize = 24;
};

struct ShapeTargets {
  std::array<double, kWheels> r{};
  std::array<double, kWheels> x{};
  std::array<double, kWheels> c{};
};

template <std::size_t N>
void shape_derivatives(const ShapeLayout& l, const ShapeGains& g, const ShapeTargets& t,
                       const std::array<double, N>& y, std::array<double, N>& d) {
  for (std::size_t i = 0; i < kWheels; ++i) {
    d[l.r(i)] = y[l.r_dot(i)];
    d[l.r_dot(i)] = critical_accel(g.a_r_1_s, t.r[i], y[l.r(i)], y[l.r_dot(i)]);
    d[l.x(i)] = y[l.x_dot(i)];
    d[l.x_dot(i)] = critical_accel(g.a_x_1_s, t.x[i], y[l.x(i)], y[l.x_dot(i)]);
    d[l.c(i)] = y[l.c_dot(i)];
    d[l.c_dot(i)] = critical_accel(g.a_align_1_s, t.c[i], y[l.c(i)], y[l.c_dot(i)]);
  }
}

// Shape states at reset: amplitude 0, offset at the measured hub offset, alignment such that
// theta(0) equals the measured outer hub angle.
template <std::size_t N>
void shape_reset(const ShapeLayout& l, const CommandMap& map, const wheg_controller_input& state,
                 const std::array<double, kWheels>& phase0, std::array<double, N>& y) {
  for (std::size_t i = 0; i < kWheels; ++i) {
    y[l.r(i)] = 0.0;
    y[l.r_dot(i)] = 0.0;
    y[l.x(i)] = state.hub_pos_rad[inner_hub(i)] - state.hub_pos_rad[outer_hub(i)];
    y[l.x_dot(i)] = 0.0;
    y[l.c(i)] = state.hub_pos_rad[outer_hub(i)] - map.theta_per_phase(i) * phase0[i];
    y[l.c_dot(i)] = 0.0;
  }
}

// Shape targets for the current command; `peak_phase_rad` is the oscillator phase at which
// the model's rectified output peaks (|sin| at pi/2, |x| at 0), which must fall when a tip
// is straight below.
template <std::size_t N>
ShapeTargets shape_targets(const ShapeLayout& l, const CommandMap& map, double peak_phase_rad,
                           const std::array<double, N>& y) {
  ShapeTargets t;
  for (std::size_t i = 0; i < kWheels; ++i) {
    const auto& w = map.wheel(i);
    t.r[i] = w.ext_amplitude_rad;
    t.x[i] = w.ext_offset_rad;
    const double c_goal = w.outer_below_rad - map.theta_per_phase(i) * peak_phase_rad;
    t.c[i] = nearest_representative(c_goal, y[l.c(i)], map.step_angle_rad(i));
  }
  return t;
}

// True when every value is finite.
template <std::size_t N>
bool all_finite(const std::array<double, N>& y) {
  for (double v : y) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Phase of a planar oscillator kept continuous across the +/- pi cut of atan2.
class PhaseUnwrapper {
 public:
  void reset(double phase_rad) {
    unwrapped_ = phase_rad;
    last_wrapped_ = std::remainder(phase_rad, kTwoPi);
  }
  double update(double wrapped_rad) {
    unwrapped_ += std::remainder(wrapped_rad - last_wrapped_, kTwoPi);
    last_wrapped_ = wrapped_rad;
    return unwrapped_;
  }
  double value() const { return unwrapped_; }

 private:
  double unwrapped_ = 0.0;
  double last_wrapped_ = 0.0;
};

}  // namespace wheg::cpg
