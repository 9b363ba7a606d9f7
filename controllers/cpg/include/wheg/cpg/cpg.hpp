#pragma once
// Pieces shared by the built-in controller plugins: the fixed-step integrator, the
// command -> per-wheel targets map (eq. 7 with facts.md 3.7, X and R from the host's
// kinematics), the critically damped tracking filters of eq. 5, seeded phases, and the
// skeleton of a CPG plugin (the parameters and state names all three share, set_params,
// the per-wheel targets). Everything here is allocation-free and exception-free on the
// update path.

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

// ---- The skeleton of a CPG plugin ---------------------------------------------------------

// Schema of every CPG: a_r, a_x, a_align, k_omega, then the model's own parameters, then
// max_step_s. cpg_params builds it; model_param(i) is the index of the model's i-th.
inline constexpr std::size_t kCommonLeadingParams = 4;
constexpr std::size_t model_param(std::size_t i) {
  return kCommonLeadingParams + i;
}

template <std::size_t N>
constexpr std::array<wheg_param_spec, N + kCommonLeadingParams + 1> cpg_params(
    const wheg_param_spec (&model)[N]) {
  std::array<wheg_param_spec, N + kCommonLeadingParams + 1> all{};
  all[0] = {"a_r", "1/s", "convergence gain of the extension amplitude r towards R (eq. 5)",
            20.0,  0.1,   200.0};
  all[1] = {"a_x", "1/s", "convergence gain of the extension offset x towards X (eq. 5)",
            20.0,  0.1,   200.0};
  all[2] = {
      "a_align", "1/s", "gain of the phase alignment c_i (start-up from the measured hubs, new h)",
      4.0,       0.1,   200.0};
  all[3] = {"k_omega", "1/s", "frequency filter gain: omega' = k_omega (omega* - omega)",
            5.0,       0.1,   100.0};
  for (std::size_t i = 0; i < N; ++i) all[kCommonLeadingParams + i] = model[i];
  all[N + kCommonLeadingParams] = {"max_step_s", "s",  "longest integrator substep (RK4)",
                                   0.01,         1e-4, 0.05};
  return all;
}

// State names of every CPG: phase_i_rad, freq_i_rad_s (the phase rate), omega_i_rad_s (the
// filtered frequency), then the model's own.
inline constexpr std::size_t kCommonStates = 3 * kWheels;

template <std::size_t N>
constexpr std::array<const char*, N + kCommonStates> cpg_state_names(
    const char* const (&model)[N]) {
  std::array<const char*, N + kCommonStates> all{"phase_0_rad",   "phase_1_rad",   "phase_2_rad",
                                                 "phase_3_rad",   "freq_0_rad_s",  "freq_1_rad_s",
                                                 "freq_2_rad_s",  "freq_3_rad_s",  "omega_0_rad_s",
                                                 "omega_1_rad_s", "omega_2_rad_s", "omega_3_rad_s"};
  for (std::size_t i = 0; i < N; ++i) all[kCommonStates + i] = model[i];
  return all;
}

// The shared parameters, read from a schema made by cpg_params.
struct CommonParams {
  ShapeGains shape;
  double k_omega_1_s = 5.0;
  double max_step_s = 0.01;
};
inline CommonParams common_params(const plugin::Params& p) {
  return {{p[0], p[1], p[2]}, p[3], p[p.size() - 1]};
}

// What every CPG plugin holds: the checked robot facts behind the command map and the
// shared parameters. Derived::apply(Params) reads its own parameters, at construction and
// on set_params, which changes the values and keeps every state (phases, filters): the next
// update carries on from the last one.
template <class Derived>
class CpgPlugin : public plugin::ControllerBase {
 public:
  int set_params(plugin::Params p, plugin::Message&) {
    common_ = common_params(p);
    static_cast<Derived*>(this)->apply(p);
    return WHEG_OK;
  }

 protected:
  CpgPlugin(const wheg_robot_facts& robot, plugin::Params p)
      : map_((check_robot(robot), robot)), common_(common_params(p)) {}

  // reset(): y zeroed, place(phase0) puts the model's oscillators at the phases drawn from
  // `seed`, the shape filters of `l` start at the measured hubs.
  template <std::size_t N, class Place>
  int restart(std::uint64_t seed, const wheg_controller_input& state, const ShapeLayout& l,
              std::array<double, N>& y, Place&& place) {
    const auto phase0 = random_phases(seed);
    y.fill(0.0);
    place(phase0);
    shape_reset(l, map_, state, phase0, y);
    map_.invalidate();
    return WHEG_OK;
  }

  // One tick of y' = f(y): RK4 substeps (at most max_step_s, and fine enough for
  // `rate_bound_rad_s`), then after_substep(); INTERNAL when y is no longer finite.
  template <std::size_t N, class F, class After>
  int integrate(double dt_s, double rate_bound_rad_s, std::array<double, N>& y, F&& f,
                After&& after_substep, plugin::Message& msg) const {
    const int n = substeps(dt_s, common_.max_step_s, rate_bound_rad_s);
    const double h = dt_s / n;
    for (int s = 0; s < n; ++s) {
      rk4_step(y, h, f);
      after_substep();
    }
    if (!all_finite(y)) return msg.fail(WHEG_ERR_INTERNAL, "oscillator state became non-finite");
    return WHEG_OK;
  }

  // omega*_i of every wheel into `omega_star`; returns the fastest of them and of the
  // filtered frequencies y[omega_base + i] (what the substeps must resolve).
  template <std::size_t N>
  double commanded_rates(const std::array<double, N>& y, std::size_t omega_base,
                         std::array<double, kWheels>& omega_star) const {
    double fastest = 0.0;
    for (std::size_t i = 0; i < kWheels; ++i) {
      omega_star[i] = map_.wheel(i).omega_star_rad_s;
      fastest = std::fmax(fastest, std::fabs(omega_star[i]));
      fastest = std::fmax(fastest, std::fabs(y[omega_base + i]));
    }
    return fastest;
  }

  CommandMap map_;
  CommonParams common_;
};

// Wheel i's hub targets from its oscillator phase phi and the model's rectified output s in
// [0, 1] (rates phi_dot, s_dot): theta = (2/N) phi + c, e = x - r s, with r, x, c the shape
// filters of `l` in y.
template <std::size_t N>
void write_wheel(const CommandMap& map, const ShapeLayout& l, const std::array<double, N>& y,
                 std::size_t i, double phi, double phi_dot, double s, double s_dot,
                 wheg_controller_output& out) {
  const double k = map.theta_per_phase(i);
  const double theta = k * phi + y[l.c(i)];
  const double theta_dot = k * phi_dot + y[l.c_dot(i)];
  const double r = y[l.r(i)];
  const double e = y[l.x(i)] - r * s;
  const double e_dot = y[l.x_dot(i)] - y[l.r_dot(i)] * s - r * s_dot;
  out.pos_rad[outer_hub(i)] = theta;
  out.pos_rad[inner_hub(i)] = theta + e;
  out.vel_rad_s[outer_hub(i)] = theta_dot;
  out.vel_rad_s[inner_hub(i)] = theta_dot + e_dot;
}

// The shared states of wheel i (phase, its rate, the filtered frequency), when the host
// gave room for all `count` names.
inline void write_common_state(wheg_controller_output& out, std::size_t count, std::size_t i,
                               double phi, double phi_dot, double omega) {
  if (out.state_count < count) return;
  out.state[i] = phi;
  out.state[kWheels + i] = phi_dot;
  out.state[2 * kWheels + i] = omega;
}

}  // namespace wheg::cpg
