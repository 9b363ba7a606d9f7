// `vanderpol`: the coupled Van der Pol network of eqs. 10-11 (after Liu et al.) with K_walk
// and the paper's fixed parameters p^2 = 2, a = 1.5, omega^2 = 5. See docs/controllers.md.
//
//   x_i' = s_i y_i
//   y_i' = s_i (a (p^2 - x_i^2) y_i - omega^2 x_ai),   x_ai = x_i + k_walk sum_j x_j
//   phi_i = -atan2(y_i, x_i) (unwrapped; the atan2 phase runs backwards, facts 3.11)
//   theta_i = (2/N) phi_i + c_i,  e_i = X_i - R_i |x_i| / (2 p^2)        (eq. 11, clamped)
//
// s_i is a time scale: with follow_speed = 1 the paper's oscillator (whose waveform the
// authors tuned against the kinematics) runs at s_i = omega_i / omega with omega_i filtered
// towards omega* = (N/2) v / h, so the wheels follow the commanded speed; the emergent
// frequency of the coupled network is not exactly omega, so neither is the wheel rate
// exactly v / h (docs/controllers.md gives the measured ratio). follow_speed = 0 runs the
// paper's fixed-frequency oscillator whatever v is.
//
// Straight lines only, as in the paper: K_walk cannot hold the phase differences that
// turning needs, so w != 0 is refused; so is v < 0 (the limit cycle is unstable in reverse
// time, so the network cannot simply run backwards).

#include <array>
#include <cmath>

#include <wheg/controller_plugin.hpp>
#include <wheg/cpg/cpg.hpp>

namespace {

using namespace wheg::cpg;

enum Param : std::size_t {
  kAr,
  kAx,
  kAlign,
  kOmega,
  kWalk,
  kPSq,
  kA,
  kOmegaSq,
  kFollow,
  kMaxStep,
  kParamCount
};

const wheg_param_spec kParams[] = {
    {"a_r", "1/s", "convergence gain of the extension difference a_e* towards R", 20.0, 0.1, 200.0},
    {"a_x", "1/s", "convergence gain of the maximum extension e* towards X", 20.0, 0.1, 200.0},
    {"a_align", "1/s", "gain of the phase alignment c_i (start-up from the measured hubs, new h)",
     4.0, 0.1, 200.0},
    {"k_omega", "1/s", "filter gain of the commanded frequency behind the time scale", 5.0, 0.1,
     100.0},
    {"k_walk", "", "off-diagonal entry of K_walk (paper: -0.2)", -0.2, -1.0, 1.0},
    {"p_sq", "", "p_i^2 (paper: 2.0)", 2.0, 0.1, 10.0},
    {"a", "", "a_i (paper: 1.5)", 1.5, 0.01, 10.0},
    {"omega_sq", "", "omega_i^2 (paper: 5.0)", 5.0, 0.1, 100.0},
    {"follow_speed", "",
     "1: time-scale the oscillator by omega*/omega so the wheels follow v; 0: fixed frequency", 1.0,
     0.0, 1.0},
    {"max_step_s", "s", "longest integrator substep (RK4)", 0.01, 1e-4, 0.05},
};
static_assert(std::size(kParams) == kParamCount);

const char* const kStateNames[] = {
    "phase_0_rad",   "phase_1_rad",   "phase_2_rad",  "phase_3_rad",   "freq_0_rad_s",
    "freq_1_rad_s",  "freq_2_rad_s",  "freq_3_rad_s", "omega_0_rad_s", "omega_1_rad_s",
    "omega_2_rad_s", "omega_3_rad_s", "x_0",          "x_1",           "x_2",
    "x_3",           "y_0",           "y_1",          "y_2",           "y_3",
    "time_scale",
};

constexpr std::size_t kX = 0;
constexpr std::size_t kY = 4;
constexpr std::size_t kOmegaState = 8;
constexpr ShapeLayout kShape{12};
constexpr std::size_t kStateSize = 12 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class VanDerPol final : public wheg::plugin::ControllerBase {
 public:
  VanDerPol(const wheg_robot_facts& robot, wheg::plugin::Params p)
      : map_((check_robot(robot), robot)) {
    gains_ = {p[kAr], p[kAx], p[kAlign]};
    k_omega_ = p[kOmega];
    k_walk_ = p[kWalk];
    p_sq_ = p[kPSq];
    a_ = p[kA];
    omega_sq_ = p[kOmegaSq];
    follow_speed_ = p[kFollow] >= 0.5;
    max_step_s_ = p[kMaxStep];
  }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    const auto phase0 = random_phases(seed);
    y_.fill(0.0);
    // Near the limit cycle (|x| about 2p) at the drawn phase: phi = -atan2(y, x).
    const double radius = 2.0 * std::sqrt(p_sq_);
    for (std::size_t i = 0; i < kWheels; ++i) {
      y_[kX + i] = radius * std::cos(phase0[i]);
      y_[kY + i] = -radius * std::sin(phase0[i]);
      phase_[i].reset(phase0[i]);
    }
    shape_reset(kShape, map_, state, phase0, y_);
    map_.invalidate();
    return WHEG_OK;
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (in.w_rad_s != 0.0) {
      return msg.fail(WHEG_ERR_BAD_COMMAND,
                      "vanderpol drives straight lines only: w_rad_s = %g refused (K_walk "
                      "cannot hold turning phase offsets; use kuramoto or hopf to turn)",
                      in.w_rad_s);
    }
    if (in.v_m_s < 0.0) {
      return msg.fail(WHEG_ERR_BAD_COMMAND,
                      "vanderpol drives forward only: v_m_s = %g refused (its limit cycle "
                      "cannot run backwards)",
                      in.v_m_s);
    }
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> omega_star{};
    double fastest_scale = 1.0;
    for (std::size_t i = 0; i < kWheels; ++i) {
      omega_star[i] = map_.wheel(i).omega_star_rad_s;
      fastest_scale = std::fmax(fastest_scale, std::fabs(omega_star[i]) / omega0());
      fastest_scale = std::fmax(fastest_scale, std::fabs(y_[kOmegaState + i]) / omega0());
    }
    const ShapeTargets targets = shape_targets(kShape, map_, 0.0, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    // In oscillator time the relaxation needs steps well under 1/(a p^2): scale the step.
    const double stiffness = fastest_scale * (omega0() + a_ * p_sq_);
    const int n = substeps(in.dt_s, max_step_s_, stiffness);
    const double h = in.dt_s / n;
    for (int s = 0; s < n; ++s) {
      rk4_step(y_, h, f);
      for (std::size_t i = 0; i < kWheels; ++i) {
        phase_[i].update(-std::atan2(y_[kY + i], y_[kX + i]));
      }
    }
    if (!all_finite(y_)) {
      return msg.fail(WHEG_ERR_INTERNAL, "oscillator state became non-finite");
    }

    State d{};
    derivatives(omega_star, targets, y_, d);
    const double shape_scale = 1.0 / (2.0 * p_sq_);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y_[kX + i];
      const double yy = y_[kY + i];
      const double r2 = x * x + yy * yy;
      const double phi = phase_[i].value();
      const double phi_dot = r2 > 1e-18 ? -(x * d[kY + i] - yy * d[kX + i]) / r2 : 0.0;
      const double k = map_.theta_per_phase(i);
      const double theta = k * phi + y_[kShape.c(i)];
      const double theta_dot = k * phi_dot + y_[kShape.c_dot(i)];
      const double raw = std::fabs(x) * shape_scale;
      const double shape = std::fmin(raw, 1.0);
      const double shape_dot = raw < 1.0 ? std::copysign(1.0, x) * d[kX + i] * shape_scale : 0.0;
      const double amp = y_[kShape.r(i)];
      const double e = y_[kShape.x(i)] - amp * shape;
      const double e_dot = y_[kShape.x_dot(i)] - y_[kShape.r_dot(i)] * shape - amp * shape_dot;
      out.pos_rad[outer_hub(i)] = theta;
      out.pos_rad[inner_hub(i)] = theta + e;
      out.vel_rad_s[outer_hub(i)] = theta_dot;
      out.vel_rad_s[inner_hub(i)] = theta_dot + e_dot;
      if (out.state_count >= std::size(kStateNames)) {
        out.state[i] = phi;
        out.state[4 + i] = phi_dot;
        out.state[8 + i] = y_[kOmegaState + i];
        out.state[12 + i] = x;
        out.state[16 + i] = yy;
      }
    }
    if (out.state_count >= std::size(kStateNames)) out.state[20] = time_scale(y_, 0);
    return WHEG_OK;
  }

 private:
  double omega0() const { return std::sqrt(omega_sq_); }
  double time_scale(const State& y, std::size_t i) const {
    return follow_speed_ ? y[kOmegaState + i] / omega0() : 1.0;
  }

  void derivatives(const std::array<double, kWheels>& omega_star, const ShapeTargets& targets,
                   const State& y, State& d) const {
    double x_sum = 0.0;
    for (std::size_t j = 0; j < kWheels; ++j) x_sum += y[kX + j];
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y[kX + i];
      const double yy = y[kY + i];
      const double x_a = x + k_walk_ * (x_sum - x);
      const double s = time_scale(y, i);
      d[kX + i] = s * yy;
      d[kY + i] = s * (a_ * (p_sq_ - x * x) * yy - omega_sq_ * x_a);
      d[kOmegaState + i] = k_omega_ * (omega_star[i] - y[kOmegaState + i]);
    }
    shape_derivatives(kShape, gains_, targets, y, d);
  }

  CommandMap map_;
  ShapeGains gains_;
  double k_omega_ = 5.0;
  double k_walk_ = -0.2;
  double p_sq_ = 2.0;
  double a_ = 1.5;
  double omega_sq_ = 5.0;
  bool follow_speed_ = true;
  double max_step_s_ = 0.01;
  State y_{};
  std::array<PhaseUnwrapper, kWheels> phase_{};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
  return wheg::plugin::table<VanDerPol>(
      "vanderpol",
      "coupled Van der Pol CPG of eqs. 10-11 with K_walk (p^2 = 2, a = 1.5, omega^2 = 5); "
      "straight lines only",
      kParams, kStateNames);
}
